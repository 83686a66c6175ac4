/* The contact law's sub-models as units, applied to a block of contacts at a time.

   Each resistance of the contact law (normal, sliding, rolling, twisting) is one unit: it declares
   the contact history it keeps (HISTORY slots, their LIGGGHTS names), the energy channel(s) its
   work goes to, and two always-inline steps built from dust_contact.h: `apply` (this step's force
   or torque, added to the grains' sums) and `work` (its channel's work over the step, then the
   force remembered for the next step's trapezoid). The tangential units take their friction law
   as a template argument: the readings (kinetic, static springs with each reset, cdt, off) are types,
   chosen once per call, so no per-contact branch or virtual call picks them.

   The pair style (pair_gran_dust.cpp) keeps each contact's history in its own arrays, one array per
   history slot and one element per contact, between neighbour-list builds. It gathers the grains'
   positions and velocities of up to BLOCK contacts into a ContactBlock, points the block at those
   contacts' history and pending work, runs the Kernel's passes over it (each a vectorised loop over
   the contacts, reading and writing the history in place) and scatters the forces. Nothing here
   knows LIGGGHTS. */

#ifndef DUST_SUBMODELS_H
#define DUST_SUBMODELS_H

#include <cstring>

#include "dust_channels.h"
#include "dust_contact.h"

namespace dust {

const int BLOCK = 32;  // contacts per block: the block's arrays stay in the L1 cache

/* ---- the contact history: each unit's slots, the offsets from the sizes ---- */
struct HistoryValue {
  const char *name;        // LIGGGHTS name (a vector is registered as name_x, name_y, name_z)
  int offset, size;        // within the unit's slots
  const char *newtonflag;  // "1": LIGGGHTS negates it when it hands the pair to the other grain
};

struct NormalSlots { enum { F_DAMP_PREV = 0, SIZE = 1 }; };
struct SlidingSlots { enum { SPRING = 0, F_PREV = 3, NXF_PREV = 6, SIZE = 9 }; };
struct RollingSlots { enum { SPRING = 0, T_PREV = 3, SIZE = 6 }; };
struct TwistingSlots { enum { SPRING = 0, T_PREV = 1, SIZE = 2 }; };

namespace history {
const int NORMAL = 0;
const int SLIDING = NORMAL + NormalSlots::SIZE;
const int ROLLING = SLIDING + SlidingSlots::SIZE;
const int TWISTING = ROLLING + RollingSlots::SIZE;
const int COUNT = TWISTING + TwistingSlots::SIZE;
}  // namespace history

/* ---- a block of contacts, one per array element ---- */
struct Lanes3 {
  double x[BLOCK], y[BLOCK], z[BLOCK];
  DUST_HOT Vec3 at(int c) const { return Vec3{x[c], y[c], z[c]}; }
  DUST_HOT void put(int c, const Vec3 &v)
  {
    x[c] = v.x;
    y[c] = v.y;
    z[c] = v.z;
  }
};

struct ContactBlock {
  int count;     // contacts in the block
  int nbroken;   // of them, contacts that are not touching (broke this step, or an unused slot)
  // gathered by the pair style
  double touching[BLOCK];  // 1: delta > 0; 0: broke this step, or an unused slot
  double active[BLOCK];    // 1: touching, or broke this step (its channels' work is still owed)
  double rsq[BLOCK], rad_i[BLOCK], rad_j[BLOCK], mass_i[BLOCK], mass_j[BLOCK];
  Lanes3 del;              // x_i - x_j
  Lanes3 v_rel, lever_w, w_rel;  // v_i - v_j, r_i w_i + r_j w_j, w_i - w_j
  double *hist[history::COUNT];         // each slot's array, at the block's first contact
  double *pending[N_WORK_CHANNELS];     // each contact's work not yet added to its grains (half of it each)
  // geometry (Eqs. 1-5, 7, 8)
  double r[BLOCK], r_c[BLOCK], delta[BLOCK], a[BLOCK];
  Lanes3 n;                      // unit normal, j -> i
  double v_n[BLOCK];             // normal part of v_c, > 0 when the grains separate
  double vrel_n[BLOCK];          // (v_i - v_j) . n, the rate of the normal channel's work
  Lanes3 v_t;                    // tangential contact velocity
  double w_twist[BLOCK];         // (w_i - w_j) . n, Eq. 7
  Lanes3 w_roll;                 // Eq. 8
  double inv_mass[BLOCK], inv_inertia[BLOCK];  // kinetic law's regularisation (3.5/m, 1/I, both grains)
  // this step's channel forces on grain i
  double f_damp[BLOCK];          // normal damping force, attractive positive
  Lanes3 f_slide, nxf;           // sliding force and n x F
  Lanes3 t_roll;                 // rolling torque
  double t_twist[BLOCK];         // twisting torque along n
  // the grains' sums, and each grain's half of the stored energies (E_POT, E_SPRING)
  Lanes3 f_i, t_i, t_j;
  double potential[BLOCK], e_spring[BLOCK];

  DUST_HOT Vec3 hist3(int slot, int c) const { return Vec3{hist[slot][c], hist[slot + 1][c], hist[slot + 2][c]}; }
  DUST_HOT void put_hist3(int slot, int c, const Vec3 &v)
  {
    hist[slot][c] = v.x;
    hist[slot + 1][c] = v.y;
    hist[slot + 2][c] = v.z;
  }
};

// what every unit reads besides the block: the material and the step
struct Params {
  Material m;
  double dt;
  double quarter_dt;   // each grain gets half of a pair's work, 1/2 (1/2 dt (F_prev + F_now) . rate)
  double kinetic_reg;  // regularisation factor of the kinetic law (native/README.md)
};

// a contact's half of one channel's work this step, owed to each of its grains until the pair style
// adds it to them (an unused slot owes nothing: its lanes hold no contact)
DUST_HOT void owe(ContactBlock &b, int channel, int c, bool active, double work)
{
  b.pending[channel][c] += active ? work : 0.0;
}

#define DUST_LANES(b) _Pragma("omp simd") for (int c = 0; c < (b).count; c++)

/* ---- geometry: Eqs. 1-5, 7, 8, for every contact of the block ---- */
template <bool KINETIC>
void geometry_pass(const Params &p, ContactBlock &b)
{
  DUST_LANES(b)
  {
    const double r = std::sqrt(b.rsq[c]);
    const double rinv = 1.0 / r;
    const double r_c = contact_r(b.rad_i[c], b.rad_j[c]);
    const double delta = overlap(b.rad_i[c], b.rad_j[c], r);
    const Vec3 n = rinv * b.del.at(c);  // Eq. 3
    const Vec3 v_rel = b.v_rel.at(c), w_rel = b.w_rel.at(c);
    const Vec3 v_c = contact_velocity(v_rel, b.lever_w.at(c), n);
    const double v_n = dot(v_c, n);
    const double w_twist = dot(w_rel, n);
    b.r[c] = r;
    b.r_c[c] = r_c;
    b.delta[c] = delta;
    b.a[c] = contact_radius(r_c, delta);
    b.n.put(c, n);
    b.v_n[c] = v_n;
    b.vrel_n[c] = dot(v_rel, n);
    b.v_t.put(c, tangential_part(v_c, v_n, n));
    b.w_twist[c] = w_twist;
    b.w_roll.put(c, tangential_part(w_rel, w_twist, n));
    if (KINETIC) {  // a grain's 3.5/m (sliding: 1/m + r^2/I) and 1/I = 2.5/(m r^2)
      b.inv_mass[c] = 3.5 / b.mass_i[c] + 3.5 / b.mass_j[c];
      b.inv_inertia[c] = 2.5 / (b.mass_i[c] * b.rad_i[c] * b.rad_i[c]) + 2.5 / (b.mass_j[c] * b.rad_j[c] * b.rad_j[c]);
    }
  }
  // a contact that broke this step owes the second half of its last trapezoid, with n = del / r
  for (int c = 0; b.nbroken && c < b.count; c++)
    if (!b.touching[c]) {
      const Vec3 n = Vec3{b.del.x[c] / b.r[c], b.del.y[c] / b.r[c], b.del.z[c] / b.r[c]};
      b.n.put(c, n);
      b.vrel_n[c] = dot(b.v_rel.at(c), n);
      b.w_twist[c] = dot(b.w_rel.at(c), n);
    }
}

/* ---- normal force, Eq. 6: channel w_fn (its damping part) and the potential e_pot ---- */
struct Normal {
  static const int SLOTS = history::NORMAL;
  static const HistoryValue *history_values(int &count)
  {
    static const HistoryValue values[] = {{"fdamp_prev", NormalSlots::F_DAMP_PREV, 1, "0"}};
    count = 1;
    return values;
  }
  // on grain i the normal force acts along -n when attractive; starts the grains' sums
  template <bool STATE>
  DUST_HOT static void apply(const Params &p, ContactBlock &b, int c)
  {
    const double adhesion = adhesion_force(p.m, b.r_c[c]);
    const double stiffness = normal_stiffness(p.m, b.a[c]);
    const double f_damp = normal_damping(p.m, stiffness, b.v_n[c]);
    const double f_normal = normal_elastic(adhesion, stiffness, b.delta[c]) + f_damp;
    b.f_damp[c] = f_damp;
    b.f_i.put(c, (-f_normal) * b.n.at(c));
    b.t_i.put(c, Vec3{0.0, 0.0, 0.0});
    b.t_j.put(c, Vec3{0.0, 0.0, 0.0});
    if (STATE) {
      b.potential[c] = normal_potential(p.m, b.a[c], b.delta[c], adhesion);
      b.e_spring[c] = 0.0;
    }
  }
  DUST_HOT static void work(const Params &p, ContactBlock &b, int c, bool tally, bool touching, bool active)
  {
    const int prev = SLOTS + NormalSlots::F_DAMP_PREV;
    const double now = touching ? b.f_damp[c] : 0.0;
    if (tally) owe(b, W_FN, c, active, -p.quarter_dt * (b.hist[prev][c] + now) * b.vrel_n[c]);
    b.hist[prev][c] = now;
  }
};

/* ---- the friction laws: the readings of a tangential resistance ----
   Each law gives the resistance's force (or torque) from its yield value, spring stiffness k,
   spring damping c, kinetic regularisation reg, rate and `whole` (the whole relative motion the
   rate is part of: v_t itself for sliding, w = w_i - w_j for rolling and twisting), for a vector
   resistance (sliding, rolling) and a scalar one (twisting, along n), and advances the spring when
   UPDATE. HAS_SPRING: the law keeps a spring whose energy is e_spring. */
struct Off {  // the resistance switched off: no force, the spring untouched
  static const bool HAS_SPRING = false;
  static const bool KINETIC = false;
  template <bool UPDATE>
  DUST_HOT static Vec3 vector(double, double, double, double, const Vec3 &, const Vec3 &, const Vec3 &, double, Vec3 &)
  {
    return Vec3{0.0, 0.0, 0.0};
  }
  template <bool UPDATE>
  DUST_HOT static double scalar(double, double, double, double, double, const Vec3 &, double, double &) { return 0.0; }
};

struct Kinetic {  // the paper's Eqs. 9, 11, 12 as written, regularised below reg
  static const bool HAS_SPRING = false;
  static const bool KINETIC = true;
  template <bool UPDATE>
  DUST_HOT static Vec3 vector(double yield, double, double, double reg, const Vec3 &rate, const Vec3 &, const Vec3 &,
                              double, Vec3 &)
  {
    return kinetic_vector(yield, reg, rate);
  }
  template <bool UPDATE>
  DUST_HOT static double scalar(double yield, double, double, double reg, double rate, const Vec3 &, double, double &)
  {
    return kinetic_scalar(yield, reg, rate);
  }
};

/* LIGGGHTS' rolling_model_cdt with torsionTorque on, for the torques: each yield value acts along its
   part of the whole relative angular velocity over |w| (dust_contact.h), unregularised. On sliding
   (whole = v_t) it would be the bare sign law, which no deck selects (pair_gran_dust.cpp). */
struct Cdt {
  static const bool HAS_SPRING = false;
  static const bool KINETIC = false;
  template <bool UPDATE>
  DUST_HOT static Vec3 vector(double yield, double, double, double, const Vec3 &rate, const Vec3 &whole, const Vec3 &,
                              double, Vec3 &)
  {
    return cdt_vector(yield, rate, whole);
  }
  template <bool UPDATE>
  DUST_HOT static double scalar(double yield, double, double, double, double rate, const Vec3 &whole, double, double &)
  {
    return cdt_scalar(yield, rate, whole);
  }
};

/* what a slipping spring keeps (dust_contact.h, "the friction laws"), and whether the dashpot is part
   of the force tested against the yield value and of the slipping force (TESTS_DASHPOT) */
struct TotalReset {
  static const bool TESTS_DASHPOT = true;
  DUST_HOT static double kept(double out, double, double) { return out; }
};
struct ElasticReset {
  static const bool TESTS_DASHPOT = true;
  DUST_HOT static double kept(double out, double c, double rate) { return out + c * rate; }
};
struct HistoryReset {  // LIGGGHTS-PUBLIC 3.8 tangential_model_history.h: out is the capped spring alone
  static const bool TESTS_DASHPOT = false;
  DUST_HOT static double kept(double out, double, double) { return out; }
};

template <class Reset>
struct Static {  // springs capped at the yield values
  static const bool HAS_SPRING = true;
  static const bool KINETIC = false;
  template <bool UPDATE>
  DUST_HOT static Vec3 vector(double yield, double k, double c, double, const Vec3 &rate, const Vec3 &, const Vec3 &n,
                              double dt, Vec3 &spring)
  {
    spring = rotate_into_plane(spring, n);
    if (UPDATE) spring = spring + dt * rate;
    const Vec3 free = spring_force(k, c, spring, rate);
    const Vec3 tested = Reset::TESTS_DASHPOT ? free : (-k) * spring;
    const double mag2 = dot(tested, tested);
    const bool slip = mag2 > yield * yield;
    const Vec3 capped = (slip ? yield / std::sqrt(mag2) : 1.0) * tested;  // capped at the yield value
    const Vec3 out = Reset::TESTS_DASHPOT ? capped : select(slip, capped, free);
    if (UPDATE) {
      const double minus_inv_k = -1.0 / k;
      const Vec3 reset = Vec3{Reset::kept(out.x, c, rate.x) * minus_inv_k, Reset::kept(out.y, c, rate.y) * minus_inv_k,
                              Reset::kept(out.z, c, rate.z) * minus_inv_k};
      spring = select(slip, reset, spring);
    }
    return out;
  }
  template <bool UPDATE>
  DUST_HOT static double scalar(double yield, double k, double c, double, double rate, const Vec3 &, double dt,
                                double &spring)
  {
    if (UPDATE) spring += rate * dt;
    const double free = -k * spring - c * rate;
    const double tested = Reset::TESTS_DASHPOT ? free : -k * spring;
    const bool slip = std::fabs(tested) > yield;
    const double out = slip ? (tested > 0.0 ? yield : -yield) : free;
    if (UPDATE) spring = slip ? -Reset::kept(out, c, rate) / k : spring;
    return out;
  }
};

/* ---- sliding, Eqs. 9-10: channels w_fs (the force) and w_ts (its torques) ---- */
template <class Law>
struct Sliding {
  static const int SLOTS = history::SLIDING;
  static const HistoryValue *history_values(int &count)
  {
    static const HistoryValue values[] = {{"slide", SlidingSlots::SPRING, 3, "1"},
                                          {"fslide_prev", SlidingSlots::F_PREV, 3, "1"},
                                          {"nxf_prev", SlidingSlots::NXF_PREV, 3, "0"}};
    count = 3;
    return values;
  }
  template <bool UPDATE, bool STATE>
  DUST_HOT static void apply(const Params &p, ContactBlock &b, int c)
  {
    const double a = b.a[c];
    const double yield = sliding_yield(p.m, a);
    const double k = sliding_stiffness(p.m, a);
    const double damping = k * p.m.spring_a;  // the spring's own damping (static law)
    // stability bound of the kinetic law's viscous branch: yield dt (1/m_i + 1/m_j + r_i^2/I_i + r_j^2/I_j)
    const double reg = Law::KINETIC ? p.kinetic_reg * yield * p.dt * b.inv_mass[c] : 0.0;
    const Vec3 n = b.n.at(c);
    Vec3 spring = b.hist3(SLOTS + SlidingSlots::SPRING, c);
    const Vec3 v_t = b.v_t.at(c);
    const Vec3 force = Law::template vector<UPDATE>(yield, k, damping, reg, v_t, v_t, n, p.dt, spring);
    const Vec3 nxf = cross(n, force);
    b.f_slide.put(c, force);
    b.nxf.put(c, nxf);
    b.f_i.put(c, b.f_i.at(c) + force);
    b.t_i.put(c, b.t_i.at(c) - b.rad_i[c] * nxf);  // Eq. 10 on i: lever arm -r_i n
    b.t_j.put(c, b.t_j.at(c) - b.rad_j[c] * nxf);  // on j: lever arm +r_j n, force -F
    if (Law::HAS_SPRING) {
      b.put_hist3(SLOTS + SlidingSlots::SPRING, c, spring);
      if (STATE) b.e_spring[c] += 0.5 * k * dot(spring, spring);
    }
  }
  DUST_HOT static void work(const Params &p, ContactBlock &b, int c, bool tally, bool touching, bool active)
  {
    const int f_prev = SLOTS + SlidingSlots::F_PREV, nxf_prev = SLOTS + SlidingSlots::NXF_PREV;
    const Vec3 zero = {0.0, 0.0, 0.0};
    const Vec3 force = select(touching, b.f_slide.at(c), zero), nxf = select(touching, b.nxf.at(c), zero);
    if (tally) {
      owe(b, W_FS, c, active, p.quarter_dt * dot(b.hist3(f_prev, c) + force, b.v_rel.at(c)));       // paper Eq. 20
      owe(b, W_TS, c, active, -p.quarter_dt * dot(b.hist3(nxf_prev, c) + nxf, b.lever_w.at(c)));   // paper Eq. 21
    }
    b.put_hist3(f_prev, c, force);
    b.put_hist3(nxf_prev, c, nxf);
  }
};

/* ---- rolling, Eq. 11: channel w_tr (yield and stiffness depend on the radii only) ---- */
template <class Law>
struct Rolling {
  static const int SLOTS = history::ROLLING;
  static const HistoryValue *history_values(int &count)
  {
    static const HistoryValue values[] = {{"roll", RollingSlots::SPRING, 3, "1"},
                                          {"troll_prev", RollingSlots::T_PREV, 3, "1"}};
    count = 2;
    return values;
  }
  template <bool UPDATE, bool STATE>
  DUST_HOT static void apply(const Params &p, ContactBlock &b, int c)
  {
    const double yield = rolling_yield(p.m, b.r_c[c]);
    const double k = rolling_stiffness(p.m, b.r_c[c]);
    const double damping = k * p.m.spring_a;
    const double reg = Law::KINETIC ? p.kinetic_reg * yield * p.dt * b.inv_inertia[c] : 0.0;
    Vec3 spring = b.hist3(SLOTS + RollingSlots::SPRING, c);
    const Vec3 torque =
        Law::template vector<UPDATE>(yield, k, damping, reg, b.w_roll.at(c), b.w_rel.at(c), b.n.at(c), p.dt, spring);
    b.t_roll.put(c, torque);
    b.t_i.put(c, b.t_i.at(c) + torque);
    b.t_j.put(c, b.t_j.at(c) - torque);
    if (Law::HAS_SPRING) {
      b.put_hist3(SLOTS + RollingSlots::SPRING, c, spring);
      if (STATE) b.e_spring[c] += 0.5 * k * dot(spring, spring);
    }
  }
  DUST_HOT static void work(const Params &p, ContactBlock &b, int c, bool tally, bool touching, bool active)
  {
    const int prev = SLOTS + RollingSlots::T_PREV;
    const Vec3 torque = select(touching, b.t_roll.at(c), Vec3{0.0, 0.0, 0.0});
    if (tally) owe(b, W_TR, c, active, p.quarter_dt * dot(b.hist3(prev, c) + torque, b.w_rel.at(c)));
    b.put_hist3(prev, c, torque);
  }
};

/* ---- twisting, Eq. 12: channel w_tt (a torque along n) ---- */
template <class Law>
struct Twisting {
  static const int SLOTS = history::TWISTING;
  static const HistoryValue *history_values(int &count)
  {
    static const HistoryValue values[] = {{"twist", TwistingSlots::SPRING, 1, "0"},
                                          {"ttwist_prev", TwistingSlots::T_PREV, 1, "0"}};
    count = 2;
    return values;
  }
  template <bool UPDATE, bool STATE>
  DUST_HOT static void apply(const Params &p, ContactBlock &b, int c)
  {
    const double a = b.a[c];
    const double yield = twisting_yield(p.m, a);
    const double k = twisting_stiffness(p.m, a);
    const double damping = k * p.m.spring_a;
    const double reg = Law::KINETIC ? p.kinetic_reg * yield * p.dt * b.inv_inertia[c] : 0.0;
    const int slot = SLOTS + TwistingSlots::SPRING;
    double spring = b.hist[slot][c];
    const double torque = Law::template scalar<UPDATE>(yield, k, damping, reg, b.w_twist[c], b.w_rel.at(c), p.dt, spring);
    const Vec3 along_n = torque * b.n.at(c);
    b.t_twist[c] = torque;
    b.t_i.put(c, b.t_i.at(c) + along_n);
    b.t_j.put(c, b.t_j.at(c) - along_n);
    if (Law::HAS_SPRING) {
      b.hist[slot][c] = spring;
      if (STATE) b.e_spring[c] += 0.5 * k * spring * spring;
    }
  }
  DUST_HOT static void work(const Params &p, ContactBlock &b, int c, bool tally, bool touching, bool active)
  {
    const int prev = SLOTS + TwistingSlots::T_PREV;
    const double torque = touching ? b.t_twist[c] : 0.0;
    if (tally) owe(b, W_TT, c, active, p.quarter_dt * (b.hist[prev][c] + torque) * b.w_twist[c]);
    b.hist[prev][c] = torque;
  }
};

/* ---- the passes: one vectorised loop per unit over a block ---- */
typedef void (*Pass)(const Params &, ContactBlock &);

template <bool STATE>
void normal_pass(const Params &p, ContactBlock &b)
{
  DUST_LANES(b) Normal::apply<STATE>(p, b, c);
}

template <class Unit, bool UPDATE, bool STATE>
void resistance_pass(const Params &p, ContactBlock &b)
{
  DUST_LANES(b) Unit::template apply<UPDATE, STATE>(p, b, c);
}

// a resistance's four compiled passes: [UPDATE][STATE]
struct ResistancePasses {
  Pass pass[2][2];
};
template <class Unit>
ResistancePasses passes_of()
{
  ResistancePasses r = {{{&resistance_pass<Unit, false, false>, &resistance_pass<Unit, false, true>},
                         {&resistance_pass<Unit, true, false>, &resistance_pass<Unit, true, true>}}};
  return r;
}

/* The energy channels' work of the step for every unit (its force now and last step's, from the
   history: the trapezoid of native/README.md "Energy channels"), this step's forces remembered for
   the next; a contact that is not touching has no history left. A contact that broke this step owes
   the second half of its last trapezoid: its forces fell from F_prev to 0. The tangential units'
   work is the same for every law, so it is written once here (Law = Off). */
template <bool TALLY>
void work_pass(const Params &p, ContactBlock &b)
{
  DUST_LANES(b)
  {
    const bool touching = b.touching[c] != 0.0, active = b.active[c] != 0.0;
    Normal::work(p, b, c, TALLY, touching, active);
    Sliding<Off>::work(p, b, c, TALLY, touching, active);
    Rolling<Off>::work(p, b, c, TALLY, touching, active);
    Twisting<Off>::work(p, b, c, TALLY, touching, active);
  }
  for (int c = 0; b.nbroken && c < b.count; c++)
    if (!b.touching[c])
      for (int k = 0; k < history::COUNT; k++) b.hist[k][c] = 0.0;
}

/* The readings of the tangential resistances, one row each: a deck names one per resistance
   (pair_gran_dust.cpp derives the name from its keywords); adding a reading is its law above and
   one row here. */
struct Reading {
  const char *name;
  bool kinetic;  // the law needs the grains' masses (its regularisation)
  ResistancePasses sliding, rolling, twisting;
};
template <class Law>
Reading reading(const char *name)
{
  Reading r = {name, Law::KINETIC, passes_of<Sliding<Law> >(), passes_of<Rolling<Law> >(),
               passes_of<Twisting<Law> >()};
  return r;
}
inline const Reading *readings(int &count)
{
  static const Reading table[] = {
      reading<Off>("off"),
      reading<Kinetic>("kinetic"),
      reading<Static<TotalReset> >("static-total"),
      reading<Static<ElasticReset> >("static-elastic"),
      reading<Static<HistoryReset> >("static-history"),
      reading<Cdt>("cdt"),
  };
  count = sizeof(table) / sizeof(table[0]);
  return table;
}
inline const Reading *find_reading(const char *name)
{
  int count = 0;
  const Reading *table = readings(count);
  for (int k = 0; k < count; k++)
    if (std::strcmp(table[k].name, name) == 0) return &table[k];
  return 0;
}

/* The passes of one call of the contact loop, in order: geometry, normal, sliding, rolling,
   twisting, the energy channels. The part names are the profile's (engine_profile). */
enum Part { GEOMETRY = 0, NORMAL, SLIDING, ROLLING, TWISTING, CHANNELS, N_KERNEL_PARTS };
inline const char *part_name(int part)
{
  static const char *const names[N_KERNEL_PARTS] = {"geometry", "normal", "sliding", "rolling", "twisting",
                                                    "energy channels"};
  return names[part];
}

struct Kernel {
  Pass pass[N_KERNEL_PARTS];
};

/* update: springs advance (a real step, not setup()'s recomputation); tally: the work channels are
   summed; state: E_POT and E_SPRING are evaluated; kinetic: some reading needs the grains' masses. */
inline Kernel make_kernel(const Reading &sliding, const Reading &rolling, const Reading &twisting, bool update,
                          bool tally, bool state, bool kinetic)
{
  Kernel k;
  k.pass[GEOMETRY] = kinetic ? &geometry_pass<true> : &geometry_pass<false>;
  k.pass[NORMAL] = state ? &normal_pass<true> : &normal_pass<false>;
  k.pass[SLIDING] = sliding.sliding.pass[update][state];
  k.pass[ROLLING] = rolling.rolling.pass[update][state];
  k.pass[TWISTING] = twisting.twisting.pass[update][state];
  k.pass[CHANNELS] = tally ? &work_pass<true> : &work_pass<false>;
  return k;
}

}  // namespace dust

#endif
