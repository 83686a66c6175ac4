/* pair_style gran model dust: see pair_gran_dust.h and native/README.md. */

#include "pair_gran_dust.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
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
const std::string STYLE = "pair_style gran model dust";

/* ---- the sub-models --------------------------------------------------------------------
   In the manner of LAMMPS GRANULAR's sub-models, each part of the contact law declares in one
   entry of SUB_MODELS (below) the deck keywords it reads, with their defaults and checks, and the
   slots of the contact history it keeps. The parser, its error messages and the registration of
   the history all read that table. The equations themselves are in dust_contact.h. */

const double INF = std::numeric_limits<double>::infinity();
const double UNSET = std::numeric_limits<double>::quiet_NaN();  // a required number's default

// the values a number may take: from lo to hi, each end included or not
struct Range {
  double lo, hi;
  bool lo_included, hi_included;
};
const Range POSITIVE = {0.0, INF, false, false};
const Range NON_NEGATIVE = {0.0, INF, true, false};
const Range POISSON = {-1.0, 0.5, false, false};

struct Choice {
  const char *name;
  int value;
};

// one deck keyword: a number (in `range`), an on/off switch or one of `choices`
struct Keyword {
  const char *name;
  const char *meaning;            // what it sets (in the message for a missing keyword)
  double DustSettings::*number;   // the member it sets, by kind (the other two are null)
  bool DustSettings::*flag;
  int DustSettings::*choice;
  Range range;                    // number: its allowed values
  bool required;                  // number: the deck must give it
  std::vector<Choice> choices;    // choice: the names the deck may give
  double default_value;           // number; switch: 1 or 0; choice: the value
};

Keyword required_number(const char *name, double DustSettings::*to, Range range, const char *meaning)
{
  Keyword k = {name, meaning, to, nullptr, nullptr, range, true, {}, UNSET};
  return k;
}

Keyword number(const char *name, double DustSettings::*to, Range range, double default_value, const char *meaning)
{
  Keyword k = {name, meaning, to, nullptr, nullptr, range, false, {}, default_value};
  return k;
}

Keyword on_off(const char *name, bool DustSettings::*to, bool default_value, const char *meaning)
{
  Keyword k = {name, meaning, nullptr, to, nullptr, NON_NEGATIVE, false, {}, default_value ? 1.0 : 0.0};
  return k;
}

Keyword choice(const char *name, int DustSettings::*to, std::vector<Choice> choices, int default_value,
               const char *meaning)
{
  Keyword k = {name, meaning, nullptr, nullptr, to, NON_NEGATIVE, false, choices, double(default_value)};
  return k;
}

// `size` doubles of each pair's history from `slot` on (PairGranDust::Slot), registered with
// LIGGGHTS as `name` (a vector as name_x, name_y, name_z); newtonflag "1": LIGGGHTS negates the
// value when it hands the pair's history to the other grain, "0": it keeps it
struct HistoryValue {
  const char *name;
  int slot, size;
  const char *newtonflag;
};

struct SubModel {
  const char *name;
  std::vector<Keyword> keywords;
  std::vector<HistoryValue> history;  // the springs, and the channel forces of the last step
};                                    // (the work trapezoid, README "Energy channels")

typedef DustSettings S;
typedef PairGranDust P;

const SubModel SUB_MODELS[] = {
    {"material",
     {required_number("youngs_modulus", &S::youngs_modulus, POSITIVE, "Young's modulus Y [Pa]"),
      required_number("poisson_ratio", &S::poisson_ratio, POISSON, "Poisson's ratio"),
      required_number("surface_energy", &S::surface_energy, NON_NEGATIVE, "surface energy gamma [J/m^2]"),
      number("youngs_modulus_factor", &S::youngs_modulus_factor, POSITIVE, 1.0, "factor on Y everywhere")},
     {}},
    {"normal",
     {required_number("damping_a", &S::damping_a, NON_NEGATIVE, "viscoelastic time A of Eq. 6 [s]")},
     {{"fdamp_prev", P::H_FD, 1, "0"}}},
    {"sliding",
     {on_off("sliding", &S::sliding, true, "sliding resistance, Eqs. 9-10")},
     {{"slide", P::H_SLIDE, 3, "1"}, {"fslide_prev", P::H_FS, 3, "1"}, {"nxf_prev", P::H_NXF, 3, "0"}}},
    {"rolling",
     {on_off("rolling", &S::rolling, true, "rolling resistance, Eq. 11"),
      required_number("rolling_yield_length", &S::rolling_yield_length, POSITIVE, "xi_yield of Eq. 11 [m]")},
     {{"roll", P::H_ROLL, 3, "1"}, {"troll_prev", P::H_TR, 3, "1"}}},
    {"twisting",
     {on_off("twisting", &S::twisting, true, "twisting resistance, Eq. 12")},
     {{"twist", P::H_TWIST, 1, "0"}, {"ttwist_prev", P::H_TT, 1, "0"}}},
    {"friction (of sliding, rolling and twisting)",
     {choice("friction", &S::friction, {{"static", dust::STATIC}, {"kinetic", dust::KINETIC}}, dust::STATIC,
             "springs capped at the yield values, or the kinetic law"),
      number("spring_damping", &S::spring_damping, NON_NEGATIVE, UNSET,  // not given: = damping_a
             "viscoelastic time of the static springs [s]"),
      choice("spring_reset", &S::spring_reset, {{"total", dust::TOTAL_RESET}, {"elastic", dust::ELASTIC_RESET}},
             dust::ELASTIC_RESET, "what a slipping spring keeps"),
      number("tangential_youngs_factor", &S::tangential_youngs_factor, POSITIVE, 1.0,
             "extra factor on Y in the yield values of Eqs. 9 and 12"),
      number("kinetic_reg", &S::kinetic_reg, POSITIVE, 2.0, "regularisation factor of the kinetic mode")},
     {}},
    {"output",
     {on_off("energy", &S::energy, true, "energy channels in fix dust_energy"),
      on_off("forces", &S::forces, true, "off: no contact forces at all (the benchmark floor)")},
     {}},
};
const int NSUB_MODELS = sizeof(SUB_MODELS) / sizeof(SUB_MODELS[0]);

/* ---- the parser and its messages, from SUB_MODELS ---- */

[[noreturn]] void stop(Error *error, const std::string &msg)
{
  error->all(FLERR, (STYLE + ": " + msg).c_str());
  std::abort();  // not reached: error->all ends the run
}

std::string keyword_error(const Keyword &k, const std::string &what)
{
  return "keyword '" + std::string(k.name) + "' " + what;
}

std::string format_number(double x)
{
  char text[32];
  snprintf(text, sizeof(text), "%g", x);
  return text;
}

// "must be > 0", "must be >= 0", "must lie in (-1, 0.5)", ...
std::string range_text(const Range &r)
{
  if (r.hi == INF) return std::string("must be ") + (r.lo_included ? ">= " : "> ") + format_number(r.lo);
  return std::string("must lie in ") + (r.lo_included ? "[" : "(") + format_number(r.lo) + ", " +
         format_number(r.hi) + (r.hi_included ? "]" : ")");
}

bool in_range(const Range &r, double x)
{
  return (r.lo_included ? x >= r.lo : x > r.lo) && (r.hi_included ? x <= r.hi : x < r.hi);
}

// "must be static or kinetic"
std::string choices_text(const Keyword &k)
{
  std::string text = "must be ";
  for (size_t c = 0; c < k.choices.size(); c++)
    text += std::string(c == 0 ? "" : c + 1 == k.choices.size() ? " or " : ", ") + k.choices[c].name;
  return text;
}

// "unknown keyword 'x' (known: material: youngs_modulus ...; normal: damping_a; ...)"
std::string unknown_text(const char *key)
{
  std::string text = std::string("unknown keyword '") + key + "' (known:";
  for (int m = 0; m < NSUB_MODELS; m++) {
    text += std::string(m == 0 ? " " : "; ") + SUB_MODELS[m].name + ":";
    for (const Keyword &k : SUB_MODELS[m].keywords) text += std::string(" ") + k.name;
  }
  return text + ")";
}

const Keyword *find_keyword(const char *key)
{
  for (int m = 0; m < NSUB_MODELS; m++)
    for (const Keyword &k : SUB_MODELS[m].keywords)
      if (strcmp(k.name, key) == 0) return &k;
  return NULL;
}

void set_default(const Keyword &k, DustSettings &s)
{
  if (k.number) s.*k.number = k.default_value;
  if (k.flag) s.*k.flag = k.default_value != 0.0;
  if (k.choice) s.*k.choice = int(k.default_value);
}

// the deck's `text` for keyword k into s, or stop with a message that names the keyword
void parse_value(Error *error, const Keyword &k, const char *text, DustSettings &s)
{
  const std::string got = std::string(", got '") + text + "'";
  if (k.number) {
    char *end = NULL;
    const double value = strtod(text, &end);
    if (end == text || *end != '\0' || !std::isfinite(value))
      stop(error, keyword_error(k, "needs a finite number" + got));
    if (!in_range(k.range, value)) stop(error, keyword_error(k, range_text(k.range) + got));
    s.*k.number = value;
  } else if (k.flag) {
    if (strcmp(text, "on") == 0 || strcmp(text, "yes") == 0) s.*k.flag = true;
    else if (strcmp(text, "off") == 0 || strcmp(text, "no") == 0) s.*k.flag = false;
    else stop(error, keyword_error(k, "must be on or off" + got));
  } else {
    for (const Choice &c : k.choices)
      if (strcmp(text, c.name) == 0) {
        s.*k.choice = c.value;
        return;
      }
    stop(error, keyword_error(k, choices_text(k) + got));
  }
}

}  // namespace

/* ---------------------------------------------------------------------- */

PairGranDust::PairGranDust(LAMMPS *lmp) : PairGran(lmp), fix_energy_(NULL), settings_done_(false)
{
  for (int m = 0; m < NSUB_MODELS; m++)
    for (const Keyword &k : SUB_MODELS[m].keywords) set_default(k, set_);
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
  if (settings_done_) stop(error, "settings given twice");
  if (narg < 2 || strcmp(arg[0], "model") != 0 || strcmp(arg[1], "dust") != 0)
    error->all(FLERR, "this engine's pair_style gran knows only 'model dust' "
                      "(pair_style gran model dust ...); run built-in models with the stock liggghts");

  std::vector<const Keyword *> given;
  for (int iarg = 2; iarg < narg; iarg += 2) {
    const Keyword *k = find_keyword(arg[iarg]);
    if (!k) stop(error, unknown_text(arg[iarg]));
    if (iarg + 1 >= narg) stop(error, keyword_error(*k, "needs a value"));
    parse_value(error, *k, arg[iarg + 1], set_);
    given.push_back(k);
  }
  for (int m = 0; m < NSUB_MODELS; m++)
    for (const Keyword &k : SUB_MODELS[m].keywords) {
      bool seen = false;
      for (const Keyword *g : given) seen = seen || g == &k;
      if (k.required && !seen)
        stop(error, keyword_error(k, std::string("is missing (required by the ") + SUB_MODELS[m].name +
                                         " sub-model: " + k.meaning + ")"));
    }

  const DustSettings &s = set_;
  mat_.youngs = s.youngs_modulus;
  mat_.poisson = s.poisson_ratio;
  mat_.gamma = s.surface_energy;
  mat_.damping_a = s.damping_a;
  mat_.xi_yield = s.rolling_yield_length;
  mat_.youngs *= s.youngs_modulus_factor;
  mat_.spring_a = std::isnan(s.spring_damping) ? s.damping_a : s.spring_damping;
  mat_.derive();
  mat_.sliding_yield_per_a2 *= s.tangential_youngs_factor;   // Eq. 9
  mat_.twisting_yield_per_a3 *= s.tangential_youngs_factor;  // Eq. 12

  register_history();

  if (set_.energy) {
    Fix *existing = modify->find_fix_id(ENERGY_FIX_ID);
    if (!existing) {
      // columns: w_fn w_fs w_tr w_ts w_tt e_pot e_spring
      const char *fixarg[] = {ENERGY_FIX_ID, "all", "property/atom", ENERGY_FIX_ID, "vector", "yes", "no", "no",
                              "0", "0", "0", "0", "0", "0", "0"};
      modify->add_fix(15, const_cast<char **>(fixarg));
      existing = modify->find_fix_id(ENERGY_FIX_ID);
    }
    if (!existing || strcmp(existing->style, "property/atom") != 0)
      stop(error, "fix 'dust_energy' exists but is not a property/atom");
    fix_energy_ = static_cast<FixPropertyAtom *>(existing);
    if (fix_energy_->size_peratom_cols != NCOLUMNS) stop(error, "fix 'dust_energy' must have 7 columns");
  }
  settings_done_ = true;
}

/* The contact history of SUB_MODELS, slot by slot: LIGGGHTS numbers the values in the order they
   are added, so each slot is added at its place in the Slot enum, and a table that leaves a slot
   out, or gives one twice, stops every run at once. */
void PairGranDust::register_history()
{
  const HistoryValue *owner[H_COUNT] = {NULL};
  for (int m = 0; m < NSUB_MODELS; m++)
    for (const HistoryValue &hv : SUB_MODELS[m].history)
      for (int k = 0; k < hv.size; k++) {
        const int slot = hv.slot + k;
        if (slot < 0 || slot >= H_COUNT || owner[slot])
          stop(error, "internal: history slot " + std::to_string(slot) + " of '" + hv.name +
                          "' is out of range or taken (SUB_MODELS and PairGranDust::Slot disagree)");
        owner[slot] = &hv;
      }
  for (int slot = 0; slot < H_COUNT; slot++) {
    const HistoryValue *hv = owner[slot];
    if (!hv)
      stop(error, "internal: no sub-model declares history slot " + std::to_string(slot) +
                      " (SUB_MODELS and PairGranDust::Slot disagree)");
    std::string name = hv->name;
    if (hv->size > 1) name += std::string("_") + "xyz"[slot - hv->slot];
    if (add_history_value(name, hv->newtonflag) != slot)
      stop(error, "internal: history value '" + name + "' was not added at slot " + std::to_string(slot));
  }
}
/* ---------------------------------------------------------------------- */

void PairGranDust::init_style()
{
  PairGran::init_style();
  if (force->newton_pair) error->all(FLERR, "pair_style gran model dust needs 'newton off'");
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "pair_style gran model dust needs atom_style sphere");
  if (set_.energy) {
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

namespace {

/* ---- the work of the energy channels (README "Energy channels") ---- */

// the channels' forces and torques of one step, as they act on grain i; the history keeps the last
// step's (slots H_FD, H_FS, H_NXF, H_TR, H_TT) for the next step's trapezoid
struct ChannelForces {
  double f_damp;  // normal damping force, attractive positive (w_fn)
  double fs[3];   // sliding force (w_fs)
  double nxf[3];  // n x fs: the sliding torques are -r_i nxf on i and -r_j nxf on j (w_ts)
  double tr[3];   // rolling torque (w_tr)
  double tt;      // twisting torque along n (w_tt)
};

// the relative motion that each channel's force works on
struct ChannelRates {
  double v_n;             // (v_i - v_j) . n
  const double *v_rel;    // v_i - v_j
  const double *lever_w;  // r_i omega_i + r_j omega_j
  const double *w_rel;    // omega_i - omega_j
  double w_twist;         // (omega_i - omega_j) . n
};

/* Each grain's half of the step's work of every channel, 1/2 (1/2 dt (F_prev + F_now) . rate), with
   F_prev from the history h and F_now = now (all zero for a contact that broke during the step);
   quarter_dt = dt / 4. Columns W_FN .. W_TT of w. */
DUST_HOT void half_step_work(const double *h, const ChannelForces &now, const ChannelRates &rate,
                             double quarter_dt, double *w)
{
  typedef PairGranDust P;
  double sum[3];
  w[P::W_FN] = -quarter_dt * (h[P::H_FD] + now.f_damp) * rate.v_n;
  for (int k = 0; k < 3; k++) sum[k] = h[P::H_FS + k] + now.fs[k];
  w[P::W_FS] = quarter_dt * dust::dot3(sum, rate.v_rel);     // paper Eq. 20
  for (int k = 0; k < 3; k++) sum[k] = h[P::H_TR + k] + now.tr[k];
  w[P::W_TR] = quarter_dt * dust::dot3(sum, rate.w_rel);
  for (int k = 0; k < 3; k++) sum[k] = h[P::H_NXF + k] + now.nxf[k];
  w[P::W_TS] = -quarter_dt * dust::dot3(sum, rate.lever_w);  // paper Eq. 21
  w[P::W_TT] = quarter_dt * (h[P::H_TT] + now.tt) * rate.w_twist;
}

// keep this step's channel forces in the history, for the next step's trapezoid
DUST_HOT void remember(double *h, const ChannelForces &now)
{
  typedef PairGranDust P;
  h[P::H_FD] = now.f_damp;
  for (int k = 0; k < 3; k++) {
    h[P::H_FS + k] = now.fs[k];
    h[P::H_NXF + k] = now.nxf[k];
    h[P::H_TR + k] = now.tr[k];
  }
  h[P::H_TT] = now.tt;
}

// add columns c0 .. c1 - 1 of a pair's share to grain i's columns and, unless ej is null, to grain
// j's (one loop per grain over a local array: the compiler adds the columns as vectors)
DUST_HOT void add_share(const double *share, int c0, int c1, double *ei, double *ej)
{
  for (int c = c0; c < c1; c++) ei[c] += share[c];
  if (ej)
    for (int c = c0; c < c1; c++) ej[c] += share[c];
}

// kinetic mode: a grain's terms of the regularisation, 3.5/m (sliding: 1/m + r^2/I) and
// 1/I = 2.5/(m r^2), kept for the last (mass, radius) seen
struct GrainInertia {
  double mass, radius, inv_mass, inv_inertia;
  DUST_HOT void update(double m, double r)
  {
    if (m == mass && r == radius) return;
    mass = m;
    radius = r;
    inv_mass = 3.5 / m;
    inv_inertia = 2.5 / (m * r * r);
  }
};

}  // namespace

/* ---------------------------------------------------------------------- */

void PairGranDust::compute_force(int eflag, int vflag, int addflag)
{
  if (addflag) error->all(FLERR, "pair_style gran model dust does not support compute pair/gran/local");
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = 0;
  if (!computeflag_ || !set_.forces) return;  // forces off: the benchmark floor (neighbour lists only)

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
  if (set_.energy && fix_energy_) energy = update && !state_columns_needed() ? 1 : 2;
  (this->*loops[set_.friction == dust::KINETIC ? 1 : 0][energy][update])();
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
  const bool sliding_on = set_.sliding, rolling_on = set_.rolling, twisting_on = set_.twisting;
  const double kinetic_reg = set_.kinetic_reg;
  const dust::SpringReset spring_reset = dust::SpringReset(set_.spring_reset);

  double cached_ri = -1.0, cached_rj = -1.0;
  dust::RadiusPair rp = {0.0, 0.0, 0.0, 0.0, 0.0};  // of (cached_ri, cached_rj)
  GrainInertia in_i = {-1.0, -1.0, 0.0, 0.0}, in_j = {-1.0, -1.0, 0.0, 0.0};  // kinetic mode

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
    double share[NCOLUMNS];  // this pair's share of each of grain i's and grain j's energy columns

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
        const double n[3] = {del[0] / w.r, del[1] / w.r, del[2] / w.r};
        const ChannelRates rate = {dust::dot3(vrel, n), vrel, lever_w, wrel, dust::dot3(wrel, n)};
        const ChannelForces none = {};
        half_step_work(h, none, rate, quarter_dt, share);
        add_share(share, 0, E_POT, ei, j_local ? energy[j] : NULL);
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
    if (kinetic) {
      in_i.update(rmass[i], radi);
      in_j.update(rmass[j], radj);
    }
    ChannelForces now;  // this step's channel forces on i (remembered in the history below)

    // normal force, Eq. 6; on grain i it acts along -n when attractive
    dust::NormalForce fn;
    dust::normal_force(m, rp, g, fn);
    now.f_damp = fn.f_damping;
    const double fnormal = fn.f_conservative + fn.f_damping;
    double fi[3], ti[3], tj[3];
    for (int k = 0; k < 3; k++) {
      fi[k] = -fnormal * g.n[k];
      ti[k] = tj[k] = 0.0;
    }
    double e_spring = 0.0;

    // sliding, Eqs. 9-10
    for (int k = 0; k < 3; k++) now.fs[k] = now.nxf[k] = 0.0;
    if (sliding_on) {
      const double yield = dust::sliding_yield(m, g);
      const double k = dust::sliding_stiffness(m, g);
      const double c = k * m.spring_a;  // the spring's own damping (static mode)
      double reg = 0.0;
      if (kinetic) {
        // stability bound of the viscous branch: yield dt (1/m_i + 1/m_j + r_i^2/I_i + r_j^2/I_j)
        const double inv_mass = in_i.inv_mass + in_j.inv_mass;
        reg = kinetic_reg * yield * dt * inv_mass;
      }
      dust::vector_resistance(mode, yield, k, c, spring_reset, reg, g.v_t, g.n, dt, update_springs,
                              &h[H_SLIDE], now.fs);
      dust::cross3(g.n, now.fs, now.nxf);
      for (int k3 = 0; k3 < 3; k3++) {
        fi[k3] += now.fs[k3];
        ti[k3] -= radi * now.nxf[k3];   // Eq. 10 on i: lever arm -r_i n
        tj[k3] -= radj * now.nxf[k3];   // on j: lever arm +r_j n, force -F
      }
      if (ENERGY && !kinetic && state) e_spring += 0.5 * k * dust::dot3(&h[H_SLIDE], &h[H_SLIDE]);
    }

    // rolling, Eq. 11 (yield and stiffness depend on the radii only)
    for (int k = 0; k < 3; k++) now.tr[k] = 0.0;
    if (rolling_on) {
      const double yield = rp.rolling_yield;
      const double k = rp.rolling_k;
      const double c = k * m.spring_a;
      double reg = 0.0;
      if (kinetic) reg = kinetic_reg * yield * dt * (in_i.inv_inertia + in_j.inv_inertia);
      dust::vector_resistance(mode, yield, k, c, spring_reset, reg, g.w_roll, g.n, dt, update_springs,
                              &h[H_ROLL], now.tr);
      for (int k3 = 0; k3 < 3; k3++) {
        ti[k3] += now.tr[k3];
        tj[k3] -= now.tr[k3];
      }
      if (ENERGY && !kinetic && state) e_spring += 0.5 * k * dust::dot3(&h[H_ROLL], &h[H_ROLL]);
    }

    // twisting, Eq. 12
    now.tt = 0.0;
    if (twisting_on) {
      const double yield = dust::twisting_yield(m, g);
      const double k = dust::twisting_stiffness(m, g);
      const double c = k * m.spring_a;
      double reg = 0.0;
      if (kinetic) reg = kinetic_reg * yield * dt * (in_i.inv_inertia + in_j.inv_inertia);
      now.tt = dust::scalar_resistance(mode, yield, k, c, spring_reset, reg, g.w_twist, dt, update_springs,
                                       &h[H_TWIST]);
      for (int k3 = 0; k3 < 3; k3++) {
        ti[k3] += now.tt * g.n[k3];
        tj[k3] -= now.tt * g.n[k3];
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

    // energy channels: the work of the step (on real steps only) and, when something can read
    // them, the energies stored now; half to each grain (README)
    if (ENERGY) {
      if (tally) {
        const ChannelRates rate = {dust::dot3(g.v_rel, g.n), g.v_rel, g.lever_w, g.w_rel, g.w_twist};
        half_step_work(h, now, rate, quarter_dt, share);
      }
      share[E_POT] = 0.5 * fn.potential;
      share[E_SPRING] = 0.5 * e_spring;
      add_share(share, tally ? 0 : int(E_POT), state ? int(NCOLUMNS) : int(E_POT), ei,
                j_local ? energy[j] : NULL);
    }
    remember(h, now);

    if (evflag) ev_tally_xyz(i, j, nlocal, 0, 0.0, 0.0, fi[0], fi[1], fi[2], del[0], del[1], del[2]);
  }
}
