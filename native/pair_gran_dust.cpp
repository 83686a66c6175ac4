/* pair_style gran model dust: see pair_gran_dust.h and native/README.md. */

#include "pair_gran_dust.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "modify.h"
#include "neigh_list.h"
#include "output.h"
#include "update.h"

using namespace LAMMPS_NS;

namespace {

const char *ENERGY_FIX_ID = "dust_energy";

// one definition of each keyword, so that an error can name it
struct Keyword {
  const char *name;
  bool required;
};

double parse_number(Error *error, const char *key, const char *text)
{
  char *end = NULL;
  const double value = strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value)) {
    std::string msg = std::string("pair_style gran model dust: keyword '") + key +
                      "' needs a finite number, got '" + text + "'";
    error->all(FLERR, msg.c_str());
  }
  return value;
}

bool parse_switch(Error *error, const char *key, const char *text)
{
  if (strcmp(text, "on") == 0 || strcmp(text, "yes") == 0) return true;
  if (strcmp(text, "off") == 0 || strcmp(text, "no") == 0) return false;
  std::string msg = std::string("pair_style gran model dust: keyword '") + key +
                    "' must be on or off, got '" + text + "'";
  error->all(FLERR, msg.c_str());
  return false;
}

void require(Error *error, bool ok, const char *key, const char *what)
{
  if (ok) return;
  std::string msg = std::string("pair_style gran model dust: keyword '") + key + "' " + what;
  error->all(FLERR, msg.c_str());
}

}  // namespace

/* ---------------------------------------------------------------------- */

PairGranDust::PairGranDust(LAMMPS *lmp) : PairGran(lmp), fix_energy_(NULL), settings_done_(false)
{
  mode_ = dust::STATIC;
  sliding_on_ = rolling_on_ = twisting_on_ = energy_on_ = forces_on_ = true;
  kinetic_reg_ = 2.0;
  spring_reset_ = dust::ELASTIC_RESET;
  std::memset(&mat_, 0, sizeof(mat_));
}

PairGranDust::~PairGranDust()
{
  // the energy accumulators outlive the pair style on purpose: a deck may switch modes
  // by re-issuing pair_style and keep summing into the same channels
}

/* ----------------------------------------------------------------------
   pair_style gran model dust youngs_modulus Y poisson_ratio NU surface_energy G
              damping_a A rolling_yield_length XI [keyword value ...]
------------------------------------------------------------------------- */

void PairGranDust::settings(int narg, char **arg)
{
  if (settings_done_) error->all(FLERR, "pair_style gran model dust: settings given twice");
  if (narg < 2 || strcmp(arg[0], "model") != 0 || strcmp(arg[1], "dust") != 0)
    error->all(FLERR, "this engine's pair_style gran knows only 'model dust' "
                      "(pair_style gran model dust ...); run built-in models with the stock liggghts");

  static const char *required[] = {"youngs_modulus", "poisson_ratio", "surface_energy",
                                   "damping_a", "rolling_yield_length"};
  const int nrequired = 5;
  bool seen[5] = {false, false, false, false, false};
  double youngs_factor = 1.0;
  double tangential_factor = 1.0;  // extra factor on Y in the yield values of Eqs. 9 and 12
  double spring_a = -1.0;  // default: damping_a
  double values[5] = {0, 0, 0, 0, 0};

  for (int iarg = 2; iarg < narg; iarg += 2) {
    const char *key = arg[iarg];
    if (iarg + 1 >= narg) {
      std::string msg = std::string("pair_style gran model dust: keyword '") + key + "' needs a value";
      error->all(FLERR, msg.c_str());
    }
    const char *val = arg[iarg + 1];
    bool known = false;
    for (int k = 0; k < nrequired; k++)
      if (strcmp(key, required[k]) == 0) {
        values[k] = parse_number(error, key, val);
        seen[k] = known = true;
      }
    if (known) continue;
    if (strcmp(key, "youngs_modulus_factor") == 0) youngs_factor = parse_number(error, key, val);
    else if (strcmp(key, "spring_damping") == 0) spring_a = parse_number(error, key, val);
    else if (strcmp(key, "kinetic_reg") == 0) kinetic_reg_ = parse_number(error, key, val);
    else if (strcmp(key, "tangential_youngs_factor") == 0) tangential_factor = parse_number(error, key, val);
    else if (strcmp(key, "spring_reset") == 0) {
      if (strcmp(val, "total") == 0) spring_reset_ = dust::TOTAL_RESET;
      else if (strcmp(val, "elastic") == 0) spring_reset_ = dust::ELASTIC_RESET;
      else require(error, false, key, "must be total or elastic");
    }
    else if (strcmp(key, "sliding") == 0) sliding_on_ = parse_switch(error, key, val);
    else if (strcmp(key, "rolling") == 0) rolling_on_ = parse_switch(error, key, val);
    else if (strcmp(key, "twisting") == 0) twisting_on_ = parse_switch(error, key, val);
    else if (strcmp(key, "energy") == 0) energy_on_ = parse_switch(error, key, val);
    else if (strcmp(key, "forces") == 0) forces_on_ = parse_switch(error, key, val);
    else if (strcmp(key, "friction") == 0) {
      if (strcmp(val, "static") == 0) mode_ = dust::STATIC;
      else if (strcmp(val, "kinetic") == 0) mode_ = dust::KINETIC;
      else require(error, false, key, "must be static or kinetic");
    } else {
      std::string msg = std::string("pair_style gran model dust: unknown keyword '") + key +
                        "' (known: youngs_modulus poisson_ratio surface_energy damping_a "
                        "rolling_yield_length youngs_modulus_factor friction sliding rolling twisting "
                        "spring_damping spring_reset tangential_youngs_factor "
                        "kinetic_reg energy forces)";
      error->all(FLERR, msg.c_str());
    }
  }
  for (int k = 0; k < nrequired; k++)
    require(error, seen[k], required[k], "is missing (a material coefficient, SI units)");

  mat_.youngs = values[0];
  mat_.poisson = values[1];
  mat_.gamma = values[2];
  mat_.damping_a = values[3];
  mat_.xi_yield = values[4];
  require(error, mat_.youngs > 0.0, "youngs_modulus", "must be > 0");
  require(error, mat_.poisson > -1.0 && mat_.poisson < 0.5, "poisson_ratio", "must lie in (-1, 0.5)");
  require(error, mat_.gamma >= 0.0, "surface_energy", "must be >= 0");
  require(error, mat_.damping_a >= 0.0, "damping_a", "must be >= 0");
  require(error, mat_.xi_yield > 0.0, "rolling_yield_length", "must be > 0");
  require(error, youngs_factor > 0.0, "youngs_modulus_factor", "must be > 0");
  require(error, spring_a == -1.0 || spring_a >= 0.0, "spring_damping", "must be >= 0");
  require(error, kinetic_reg_ > 0.0, "kinetic_reg", "must be > 0");
  require(error, tangential_factor > 0.0, "tangential_youngs_factor", "must be > 0");
  mat_.youngs *= youngs_factor;
  mat_.spring_a = spring_a < 0.0 ? mat_.damping_a : spring_a;
  mat_.derive();
  mat_.sliding_yield_per_a2 *= tangential_factor;   // Eq. 9
  mat_.twisting_yield_per_a3 *= tangential_factor;  // Eq. 12

  // history: springs and the previous step's channel forces (trapezoidal work, README)
  add_history_value("slide_x", "1");
  add_history_value("slide_y", "1");
  add_history_value("slide_z", "1");
  add_history_value("roll_x", "1");
  add_history_value("roll_y", "1");
  add_history_value("roll_z", "1");
  add_history_value("twist", "0");
  add_history_value("fdamp_prev", "0");
  add_history_value("fslide_prev_x", "1");
  add_history_value("fslide_prev_y", "1");
  add_history_value("fslide_prev_z", "1");
  add_history_value("nxf_prev_x", "0");
  add_history_value("nxf_prev_y", "0");
  add_history_value("nxf_prev_z", "0");
  add_history_value("troll_prev_x", "1");
  add_history_value("troll_prev_y", "1");
  add_history_value("troll_prev_z", "1");
  add_history_value("ttwist_prev", "0");

  if (energy_on_) {
    Fix *existing = modify->find_fix_id(ENERGY_FIX_ID);
    if (!existing) {
      // columns: w_fn w_fs w_tr w_ts w_tt e_pot e_spring
      const char *fixarg[] = {ENERGY_FIX_ID, "all", "property/atom", ENERGY_FIX_ID, "vector", "yes", "no", "no",
                              "0", "0", "0", "0", "0", "0", "0"};
      modify->add_fix(15, const_cast<char **>(fixarg));
      existing = modify->find_fix_id(ENERGY_FIX_ID);
    }
    if (!existing || strcmp(existing->style, "property/atom") != 0)
      error->all(FLERR, "pair_style gran model dust: fix 'dust_energy' exists but is not a property/atom");
    fix_energy_ = static_cast<FixPropertyAtom *>(existing);
    if (fix_energy_->size_peratom_cols != NCOLUMNS)
      error->all(FLERR, "pair_style gran model dust: fix 'dust_energy' must have 7 columns");
  }
  settings_done_ = true;
}

/* ---------------------------------------------------------------------- */

void PairGranDust::init_style()
{
  PairGran::init_style();
  if (force->newton_pair) error->all(FLERR, "pair_style gran model dust needs 'newton off'");
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "pair_style gran model dust needs atom_style sphere");
  if (energy_on_) {
    fix_energy_ = static_cast<FixPropertyAtom *>(modify->find_fix_id(ENERGY_FIX_ID));
    if (!fix_energy_) error->all(FLERR, "pair_style gran model dust: fix 'dust_energy' was deleted");
  }
}

bool PairGranDust::contact_match(const std::string mtype, const std::string model)
{
  return mtype == "model" && model == "dust";
}

int64_t PairGranDust::hashcode()
{
  return 0x64757374LL;  // "dust"
}

void *PairGranDust::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, "computeflag") == 0) return (void *)&computeflag_;
  return NULL;
}

/* ---------------------------------------------------------------------- */

void PairGranDust::compute_force(int eflag, int vflag, int addflag)
{
  if (addflag) error->all(FLERR, "pair_style gran model dust does not support compute pair/gran/local");
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;
  if (!computeflag_ || !forces_on_) return;  // forces off: the benchmark floor (neighbour lists only)

  // the contact loop, compiled once per (friction mode, energy channels on, springs updated):
  // the flags are fixed for a whole call, so each variant carries only its own branches
  typedef void (PairGranDust::*Loop)();
  static const Loop loops[2][3][2] = {
      {{&PairGranDust::compute_impl<dust::STATIC, 0, 0>, &PairGranDust::compute_impl<dust::STATIC, 0, 1>},
       {&PairGranDust::compute_impl<dust::STATIC, 1, 0>, &PairGranDust::compute_impl<dust::STATIC, 1, 1>},
       {&PairGranDust::compute_impl<dust::STATIC, 2, 0>, &PairGranDust::compute_impl<dust::STATIC, 2, 1>}},
      {{&PairGranDust::compute_impl<dust::KINETIC, 0, 0>, &PairGranDust::compute_impl<dust::KINETIC, 0, 1>},
       {&PairGranDust::compute_impl<dust::KINETIC, 1, 0>, &PairGranDust::compute_impl<dust::KINETIC, 1, 1>},
       {&PairGranDust::compute_impl<dust::KINETIC, 2, 0>, &PairGranDust::compute_impl<dust::KINETIC, 2, 1>}}};
  const int update = shearupdate_ != 0 ? 1 : 0;  // 0 while setup() recomputes forces
  // energy: 0 off; 1 the work columns only; 2 also E_POT and E_SPRING, the energy stored now
  // (not cumulative), evaluated only when something can read them (state_columns_needed())
  int energy = 0;
  if (energy_on_ && fix_energy_) energy = update && !state_columns_needed() ? 1 : 2;
  (this->*loops[mode_ == dust::KINETIC ? 1 : 0][energy][update])();
}

/* Whether this step's E_POT and E_SPRING columns can be read by anything: on output steps
   (thermo, any dump, restart: output->next is the next of them, and the force computation of a
   step comes before its output), at the last step of a run (the input script may evaluate
   variables after it), and on every step if the deck has a fix outside a short list of fixes known
   not to read per-atom data between output steps (fix ave/time, print, halt, ... might). */
bool PairGranDust::state_columns_needed()
{
  const bigint step = update->ntimestep;
  if (step == output->next || step == update->laststep) return true;
  static const char *quiet[] = {"nve/sphere", "nve/noforce", "nve", "viscous", "property/global",
                                "property/atom", "contacthistory", "gravity"};
  for (int k = 0; k < modify->nfix; k++) {
    const char *style = modify->fix[k]->style;
    bool known = false;
    for (unsigned q = 0; q < sizeof(quiet) / sizeof(quiet[0]); q++)
      if (strcmp(style, quiet[q]) == 0 || (strcmp(quiet[q], "contacthistory") == 0 && strncmp(style, quiet[q], 14) == 0))
        known = true;
    if (!known) return true;
  }
  return false;
}

/* MODE: dust::STATIC or dust::KINETIC; ENERGY: the dust_energy channels are kept (1: the work
   columns; 2: also E_POT and E_SPRING);
   UPDATE: a real step (springs advance and work is tallied), not setup()'s recomputation. */
template <int MODE, int ENERGY, int UPDATE>
void PairGranDust::compute_impl()
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  double *radius = atom->radius;
  double *rmass = atom->rmass;
  const int nlocal = atom->nlocal;

  const int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  int **first_flag = listgranhistory->firstneigh;
  double **first_hist = listgranhistory->firstdouble;
  const int stride = dnum();

  const double dt = update->dt;
  const bool update_springs = UPDATE;
  const bool tally = ENERGY && UPDATE;  // work is tallied on real steps only
  // each grain gets half of a pair's work, 1/2 (1/2 dt (F_prev + F_now) . v): the factor 1/4 dt
  const double quarter_dt = 0.25 * dt;
  double **energy = ENERGY ? fix_energy_->array_atom : NULL;
  // E_POT and E_SPRING are the energy stored *now* (not cumulative like the work columns), so
  // they are evaluated only on steps where something can read them (ENERGY == 2, see
  // compute_force); on other steps they keep stale values that nothing reads.
  const bool state = ENERGY == 2;
  if (state)
    for (int i = 0; i < nlocal; i++) energy[i][E_POT] = energy[i][E_SPRING] = 0.0;

  // the run's constants as locals: no store through f, torque or the history can change them,
  // so the compiler keeps them in registers
  const dust::Material m = mat_;
  const dust::FrictionMode mode = dust::FrictionMode(MODE);
  const bool kinetic = MODE == dust::KINETIC;
  const bool sliding_on = sliding_on_, rolling_on = rolling_on_, twisting_on = twisting_on_;
  const double kinetic_reg = kinetic_reg_;
  const dust::SpringReset spring_reset = spring_reset_;

  double cached_ri = -1.0, cached_rj = -1.0;
  dust::RadiusPair rp = {0.0, 0.0, 0.0, 0.0, 0.0};  // of (cached_ri, cached_rj)
  // kinetic mode: each grain's terms of the regularisation, 3.5/m (sliding) and 1/I = 2.5/(m r^2)
  double cached_mi = -1.0, cached_ri_kin = -1.0, inv_mass_i = 0.0, inv_inertia_i = 0.0;
  double cached_mj = -1.0, cached_rj_kin = -1.0, inv_mass_j = 0.0, inv_inertia_j = 0.0;

  // pass 1: the pairs that need work this step, in neighbour-list order -- touching (delta > 0,
  // Eq. 1), or separated with a contact history still to close -- with r = |x_i - x_j| and 1/r.
  // The square root and the division head the longest chain of dependent operations of a
  // contact; here the pairs are independent, so the CPU overlaps them. The list is kept without
  // branches (each slot is written, the count advances only for a pair that needs work), and
  // pass 2 is one flat loop: no short per-grain loops whose ends the CPU mispredicts.
  int npairs = 0;
  for (int ii = 0; ii < inum; ii++) npairs += numneigh[ilist[ii]];
  if (int(work_.size()) < npairs) work_.resize(npairs);
  WorkPair *work = work_.data();
  int nwork = 0;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int *jlist = firstneigh[i];
    const int *flags = first_flag[i];
    const int jnum = numneigh[i];
    const double radi = radius[i];
    const double xi[3] = {x[i][0], x[i][1], x[i][2]};
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double del[3] = {xi[0] - x[j][0], xi[1] - x[j][1], xi[2] - x[j][2]};
      const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
      const double radsum = radi + radius[j];
      const bool touching = rsq < radsum * radsum;
      WorkPair &w = work[nwork];
      w.i = i;
      w.j = j;
      w.jj = jj;
      w.touching = touching;
      w.r = std::sqrt(rsq);
      w.rinv = 1.0 / w.r;
      nwork += touching || flags[jj];
    }
  }

  // pass 2: the contact law, pair by pair (grain i's sums go straight into f[i], torque[i],
  // energy[i]: no pair of i touches them as j, so the sums are the same)
  for (int p = 0; p < nwork; p++) {
    const WorkPair &w = work[p];
    const int i = w.i, j = w.j;
    int *flag = &first_flag[i][w.jj];
    double *h = &first_hist[i][stride * w.jj];
    const double radi = radius[i], radj = radius[j];
    const double *xi = x[i], *vi = v[i], *wi = omega[i];
    const double del[3] = {xi[0] - x[j][0], xi[1] - x[j][1], xi[2] - x[j][2]};
    double *ei = ENERGY ? energy[i] : NULL;
    const bool j_local = j < nlocal;

    if (!w.touching) {
      // no contact (delta <= 0, Eq. 1). A contact that broke during this step still owes
      // the second half of its last trapezoid: its forces fell from F_prev to 0.
      if (tally) {
        double vrel[3], lever_w[3], wrel[3];
        for (int k = 0; k < 3; k++) {
          vrel[k] = vi[k] - v[j][k];
          lever_w[k] = radi * wi[k] + radj * omega[j][k];
          wrel[k] = wi[k] - omega[j][k];
        }
        const double r = w.r;
        const double n[3] = {del[0] / r, del[1] / r, del[2] / r};
        double w_half[5];  // each grain's half of 1/2 dt (F_prev + 0) . v
        w_half[W_FN] = -quarter_dt * h[H_FD] * dust::dot3(vrel, n);
        w_half[W_FS] = quarter_dt * dust::dot3(&h[H_FS], vrel);
        w_half[W_TR] = quarter_dt * dust::dot3(&h[H_TR], wrel);
        w_half[W_TS] = -quarter_dt * dust::dot3(&h[H_NXF], lever_w);
        w_half[W_TT] = quarter_dt * h[H_TT] * dust::dot3(wrel, n);
        for (int c = 0; c < 5; c++) {
          ei[c] += w_half[c];
          if (j_local) energy[j][c] += w_half[c];
        }
      }
      *flag = 0;
      std::memset(h, 0, sizeof(double) * H_COUNT);
      continue;
    }
    *flag = 1;

    const double r = w.r, rinv = w.rinv;  // pass 1
    if (radi != cached_ri || radj != cached_rj) {
      cached_ri = radi;
      cached_rj = radj;
      dust::radius_pair(m, radi, radj, rp);
    }
    dust::Geometry g;
    dust::contact_geometry(del, r, rinv, radi, radj, rp, vi, v[j], wi, omega[j], g);
    if (kinetic && (rmass[i] != cached_mi || radi != cached_ri_kin)) {
      cached_mi = rmass[i];
      cached_ri_kin = radi;
      inv_mass_i = 3.5 / rmass[i];
      inv_inertia_i = 2.5 / (rmass[i] * radi * radi);
    }
    if (kinetic && (rmass[j] != cached_mj || radj != cached_rj_kin)) {
      cached_mj = rmass[j];
      cached_rj_kin = radj;
      inv_mass_j = 3.5 / rmass[j];
      inv_inertia_j = 2.5 / (rmass[j] * radj * radj);
    }

    // normal force, Eq. 6; on grain i it acts along -n when attractive
    dust::NormalForce fn;
    dust::normal_force(m, rp, g, fn);
    const double fnormal = fn.f_conservative + fn.f_damping;
    double fi[3], ti[3], tj[3];
    for (int k = 0; k < 3; k++) {
      fi[k] = -fnormal * g.n[k];
      ti[k] = tj[k] = 0.0;
    }
    double e_spring = 0.0;

    // sliding, Eqs. 9-10
    double fs[3] = {0.0, 0.0, 0.0}, nxf[3] = {0.0, 0.0, 0.0};
    if (sliding_on) {
      const double yield = dust::sliding_yield(m, g);
      const double k = dust::sliding_stiffness(m, g);
      const double c = k * m.spring_a;  // the spring's own damping (static mode)
      double reg = 0.0;
      if (kinetic) {
        // stability bound of the viscous branch: yield dt (1/m_i + 1/m_j + r_i^2/I_i + r_j^2/I_j)
        const double inv_mass = inv_mass_i + inv_mass_j;
        reg = kinetic_reg * yield * dt * inv_mass;
      }
      dust::vector_resistance(mode, yield, k, c, spring_reset, reg, g.v_t, g.n, dt, update_springs,
                              &h[H_SLIDE], fs);
      dust::cross3(g.n, fs, nxf);
      for (int k3 = 0; k3 < 3; k3++) {
        fi[k3] += fs[k3];
        ti[k3] -= radi * nxf[k3];   // Eq. 10 on i: lever arm -r_i n
        tj[k3] -= radj * nxf[k3];   // on j: lever arm +r_j n, force -F
      }
      if (ENERGY && !kinetic && state) e_spring += 0.5 * k * dust::dot3(&h[H_SLIDE], &h[H_SLIDE]);
    }

    // rolling, Eq. 11 (yield and stiffness depend on the radii only)
    double tr[3] = {0.0, 0.0, 0.0};
    if (rolling_on) {
      const double yield = rp.rolling_yield;
      const double k = rp.rolling_k;
      const double c = k * m.spring_a;
      double reg = 0.0;
      if (kinetic) reg = kinetic_reg * yield * dt * (inv_inertia_i + inv_inertia_j);
      dust::vector_resistance(mode, yield, k, c, spring_reset, reg, g.w_roll, g.n, dt, update_springs,
                              &h[H_ROLL], tr);
      for (int k3 = 0; k3 < 3; k3++) {
        ti[k3] += tr[k3];
        tj[k3] -= tr[k3];
      }
      if (ENERGY && !kinetic && state) e_spring += 0.5 * k * dust::dot3(&h[H_ROLL], &h[H_ROLL]);
    }

    // twisting, Eq. 12
    double tt = 0.0;
    if (twisting_on) {
      const double yield = dust::twisting_yield(m, g);
      const double k = dust::twisting_stiffness(m, g);
      const double c = k * m.spring_a;
      double reg = 0.0;
      if (kinetic) reg = kinetic_reg * yield * dt * (inv_inertia_i + inv_inertia_j);
      tt = dust::scalar_resistance(mode, yield, k, c, spring_reset, reg, g.w_twist, dt, update_springs,
                                   &h[H_TWIST]);
      for (int k3 = 0; k3 < 3; k3++) {
        ti[k3] += tt * g.n[k3];
        tj[k3] -= tt * g.n[k3];
      }
      if (ENERGY && !kinetic && state) e_spring += 0.5 * k * h[H_TWIST] * h[H_TWIST];
    }

    for (int k = 0; k < 3; k++) {
      f[i][k] += fi[k];
      torque[i][k] += ti[k];
    }
    if (j_local) {
      for (int k = 0; k < 3; k++) {
        f[j][k] -= fi[k];
        torque[j][k] += tj[k];
      }
    }

    // energy channels: trapezoidal work of each channel over the step, with the
    // half-step velocities LIGGGHTS holds here; half to each grain (README)
    if (ENERGY) {
      double e_add[NCOLUMNS];  // this pair's share of each of grain i's and grain j's columns
      if (tally) {
        const double vn_rel = dust::dot3(g.v_rel, g.n);
        double avg[3];  // each grain's half of W = 1/2 dt (F_prev + F_now) . v
        e_add[W_FN] = -quarter_dt * (h[H_FD] + fn.f_damping) * vn_rel;
        for (int k = 0; k < 3; k++) avg[k] = h[H_FS + k] + fs[k];
        e_add[W_FS] = quarter_dt * dust::dot3(avg, g.v_rel);
        for (int k = 0; k < 3; k++) avg[k] = h[H_TR + k] + tr[k];
        e_add[W_TR] = quarter_dt * dust::dot3(avg, g.w_rel);
        for (int k = 0; k < 3; k++) avg[k] = h[H_NXF + k] + nxf[k];
        e_add[W_TS] = -quarter_dt * dust::dot3(avg, g.lever_w);
        e_add[W_TT] = quarter_dt * (h[H_TT] + tt) * g.w_twist;
      }
      e_add[E_POT] = 0.5 * fn.potential;
      e_add[E_SPRING] = 0.5 * e_spring;
      // one loop per grain over a local array: the compiler adds the columns as vectors
      const int c0 = tally ? 0 : int(E_POT);        // work is tallied on real steps only
      const int c1 = state ? int(NCOLUMNS) : int(E_POT);  // the stored energies only when read
      for (int c = c0; c < c1; c++) ei[c] += e_add[c];
      if (j_local)
        for (int c = c0; c < c1; c++) energy[j][c] += e_add[c];
    }
    // remember this step's channel forces for the next trapezoid
    h[H_FD] = fn.f_damping;
    for (int k = 0; k < 3; k++) {
      h[H_FS + k] = fs[k];
      h[H_NXF + k] = nxf[k];
      h[H_TR + k] = tr[k];
    }
    h[H_TT] = tt;

    if (evflag) ev_tally_xyz(i, j, nlocal, 0, 0.0, 0.0, fi[0], fi[1], fi[2], del[0], del[1], del[2]);
  }
}
