/* The adhesive granular contact law of Umstaetter & Urbassek (2021), paper Eqs. 1-12.

   Pure arithmetic on plain doubles: no LIGGGHTS type appears here, so every equation of
   the paper sits in exactly one visible place below. The pair style (pair_gran_dust.cpp)
   walks the neighbour list, owns the contact history and calls these pieces, one per
   sub-model (geometry, normal, sliding, rolling, twisting), in the spirit of the LAMMPS
   GRANULAR package.

   The paper writes every formula for equal radii r. For radii r_i, r_j we use the
   reduced radius R* = r_i r_j / (r_i + r_j) and write the paper's r as r_c = 2 R*
   (r_c = r for equal radii), so each formula keeps the paper's form. Lever arms of the
   sliding force are the grain radii r_i, r_j (paper: r).

   Sign conventions: n points from j to i (Eq. 3); "force" and "torque" mean those acting
   on grain i; grain j receives the opposite force and, for rolling and twisting, the
   opposite torque (the sliding torque acts with the same sense on both grains). */

#ifndef DUST_CONTACT_H
#define DUST_CONTACT_H

#include <cmath>

namespace dust {

// the pieces of the contact loop that GCC would otherwise keep out of line in some of its twelve
// variants (a call per pair, and the pair's forces held in memory across it)
#define DUST_HOT inline __attribute__((always_inline))

inline double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline void cross3(const double *a, const double *b, double *c)
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

enum FrictionMode { STATIC = 0, KINETIC = 1 };

/* Material constants as the contact law uses them (SI), and the material-only prefactors of
   the per-contact formulas below, evaluated once per run by derive(). Each per-contact function
   writes its paper equation out in full and names the prefactor it takes from here. */
struct Material {
  double youngs;      // Y_eff = Y * youngs_modulus_factor [Pa]
  double poisson;     // nu
  double gamma;       // surface energy [J/m^2]
  double damping_a;   // A, viscoelastic time of Eq. 6 [s]
  double xi_yield;    // rolling yield length of Eq. 11 [m]
  double spring_a;    // viscoelastic time of the static friction springs [s]
  double M;           // indentation modulus Y_eff / (1 - nu^2) [Pa]
  double G;           // shear modulus Y_eff / (2 (1 + nu)) [Pa]
  // prefactors (derive()):
  double adhesion_per_r;        // 2 pi gamma                 Eq. 6  (adhesion 2 pi gamma r)
  double normal_per_a;          // (2/3) M                    Eq. 6  (stiffness (2/3) M a)
  double potential_per_a;       // (4/15) M                   U(delta) = (4/15) M a delta^2 - ...
  double sliding_yield_per_a2;  // Y pi / (4 (1 + nu))        Eq. 9
  double rolling_yield_per_r;   // 4 pi gamma                 Eq. 11 (times r xi_yield)
  double twisting_yield_per_a3; // (2/3) Y / ((1 + nu) pi)    Eq. 12
  double sliding_k_per_a;       // 8 G / (2 (2 - nu))         Mindlin k_s = 8 a G / (2 (2 - nu))
  double twisting_k_per_a3;     // (8/3) G                    Lubkin kappa_t = (8/3) G a^3

  void derive()
  {
    M = youngs / (1.0 - poisson * poisson);
    G = youngs / (2.0 * (1.0 + poisson));
    adhesion_per_r = 2.0 * M_PI * gamma;
    normal_per_a = 2.0 / 3.0 * M;
    potential_per_a = 4.0 / 15.0 * M;
    sliding_yield_per_a2 = youngs / (4.0 * (1.0 + poisson)) * M_PI;
    rolling_yield_per_r = 4.0 * M_PI * gamma;
    twisting_yield_per_a3 = 2.0 / 3.0 * youngs / (1.0 + poisson) / M_PI;
    sliding_k_per_a = 8.0 * G / (2.0 * (2.0 - poisson));
    twisting_k_per_a3 = 8.0 / 3.0 * G;
  }
};

/* What depends on the two radii only (radius_pair() below; the pair style caches it, so a
   monodisperse run evaluates it once). */
struct RadiusPair {
  double r_c;            // the paper's r, 2 R* = 2 r_i r_j / (r_i + r_j)
  double sqrt_half_rc;   // sqrt(r_c / 2), Eq. 2
  double adhesion;       // 2 pi gamma r, Eq. 6
  double rolling_yield;  // Eq. 11
  double rolling_k;      // rolling spring stiffness (below)
};

/* ---- geometry: Eqs. 1-5, 7, 8 -------------------------------------------------- */
struct Geometry {
  double r_c;        // the paper's r, 2 R*
  double delta;      // overlap
  double a;          // contact radius
  double n[3];       // unit normal, j -> i
  double v_rel[3];   // v_i - v_j
  double v_n;        // normal component of v_c, > 0 when the grains separate
  double v_t[3];     // tangential contact velocity
  double lever_w[3]; // r_i omega_i + r_j omega_j (Eq. 4)
  double w_rel[3];   // omega_i - omega_j
  double w_twist;    // (omega . n), Eq. 7 as a scalar along n
  double w_roll[3];  // Eq. 8
};

/* r = |x_i - x_j| and rinv = 1 / r come from the caller; r_c and sqrt(r_c / 2) depend on the radii
   only: they come from the cached RadiusPair. */
inline void contact_geometry(const double *del, double r, double rinv, double rad_i, double rad_j, const RadiusPair &p,
                             const double *v_i, const double *v_j, const double *w_i, const double *w_j,
                             Geometry &g)
{
  g.r_c = p.r_c;
  g.delta = rad_i + rad_j - r;                          // Eq. 1: delta = 2r - |x_i - x_j|
  g.a = p.sqrt_half_rc * std::sqrt(g.delta);            // Eq. 2: a = sqrt(delta r / 2)
  for (int k = 0; k < 3; k++) g.n[k] = del[k] * rinv;   // Eq. 3, rinv = 1 / r
  double lever_x_n[3];
  for (int k = 0; k < 3; k++) {
    g.v_rel[k] = v_i[k] - v_j[k];
    g.lever_w[k] = rad_i * w_i[k] + rad_j * w_j[k];
    g.w_rel[k] = w_i[k] - w_j[k];
  }
  cross3(g.lever_w, g.n, lever_x_n);
  double v_c[3];
  for (int k = 0; k < 3; k++) v_c[k] = g.v_rel[k] - lever_x_n[k];  // Eq. 4: v_c = v_i - v_j - r (w_i + w_j) x n
  g.v_n = dot3(v_c, g.n);
  for (int k = 0; k < 3; k++) g.v_t[k] = v_c[k] - g.v_n * g.n[k];  // Eq. 5 (t = v_t / |v_t|)
  g.w_twist = dot3(g.w_rel, g.n);                                  // Eq. 7
  for (int k = 0; k < 3; k++) g.w_roll[k] = g.w_rel[k] - g.w_twist * g.n[k];  // Eq. 8
}

/* ---- normal force: Eq. 6 and its potential ---------------------------------------
   F_n = 2 pi gamma r - (2/3) M sqrt(r delta / 2) (delta + A d(delta)/dt), positive = attractive.
   The paper's v_n enters as the approach rate d(delta)/dt = -v_n, so the damping term always
   opposes the normal motion (it dissipates). The conservative part derives from
   U(delta) = (4/15) M sqrt(r/2) delta^(5/2) - 2 pi gamma r delta, U(0) = 0. */
struct NormalForce {
  double f_conservative;  // Hertz + adhesion, attractive positive
  double f_damping;       // viscoelastic part, attractive positive
  double potential;       // U(delta)
};

inline void normal_force(const Material &m, const RadiusPair &p, const Geometry &g, NormalForce &out)
{
  const double adhesion = p.adhesion;                               // 2 pi gamma r
  const double stiffness = m.normal_per_a * g.a;                    // (2/3) M sqrt(r delta / 2)
  const double ddelta_dt = -g.v_n;
  out.f_conservative = adhesion - stiffness * g.delta;              // Eq. 6, elastic + adhesive
  out.f_damping = -stiffness * m.damping_a * ddelta_dt;             // Eq. 6, A term
  out.potential = m.potential_per_a * g.a * g.delta * g.delta - adhesion * g.delta;  // (4/15) M sqrt(r/2) delta^(5/2) = (4/15) M a delta^2
}

/* ---- yield values: Eqs. 9, 11, 12 -------------------------------------------------- */
inline double sliding_yield(const Material &m, const Geometry &g)
{
  return m.sliding_yield_per_a2 * g.a * g.a;               // Eq. 9: F_y = Y / (4 (1 + nu)) pi a^2
}
inline double rolling_yield(const Material &m, double r_c)
{
  return m.rolling_yield_per_r * r_c * m.xi_yield;         // Eq. 11: tau_y = 4 pi gamma r xi_yield
}
inline double twisting_yield(const Material &m, const Geometry &g)
{
  return m.twisting_yield_per_a3 * g.a * g.a * g.a;       // Eq. 12: tau_y = (2/3) Y / (1 + nu) a^3 / pi
}

/* ---- static-mode spring stiffnesses (documented in native/README.md) ---------------
   sliding:  Mindlin's tangential stiffness of two like spheres, k_s = 8 a G / (2 (2 - nu)).
   rolling:  kappa_r = yield torque / yield angle, the yield angle being xi_yield / R*
             (Dominik & Tielens 1995: the rolling displacement is R* times the angle).
   twisting: the no-slip torsional stiffness of a circular contact between two like
             bodies (Lubkin 1951), kappa_t = (8/3) G a^3. */
inline double sliding_stiffness(const Material &m, const Geometry &g)
{
  return m.sliding_k_per_a * g.a;                          // k_s = 8 a G / (2 (2 - nu))
}
inline double rolling_stiffness(const Material &m, double r_c)
{
  return rolling_yield(m, r_c) * (r_c / 2.0) / m.xi_yield;
}
inline double twisting_stiffness(const Material &m, const Geometry &g)
{
  return m.twisting_k_per_a3 * g.a * g.a * g.a;
}

inline void radius_pair(const Material &m, double rad_i, double rad_j, RadiusPair &p)
{
  p.r_c = 2.0 * rad_i * rad_j / (rad_i + rad_j);
  p.sqrt_half_rc = std::sqrt(0.5 * p.r_c);
  p.adhesion = m.adhesion_per_r * p.r_c;
  p.rolling_yield = rolling_yield(m, p.r_c);
  p.rolling_k = rolling_stiffness(m, p.r_c);
}

/* Keep a history vector in the tangent plane: drop its normal part, keep its length.
   The length-preserving factor is s = |h| / |h - (h.n) n| = 1 / sqrt(1 - eps), eps = (h.n)^2 / |h|^2.
   1 / |h|^2 depends on the stored history only, not on this step's normal n, so its division runs
   off the contact's chain of dependent operations (n -> h.n -> s -> spring -> force). The normal part
   gained in one step is tiny, so s is the expansion 1 + eps/2 + 3 eps^2/8 whenever eps < 1e-5 (the
   first term left out, 5 eps^3/16 < 3.2e-16, is below rounding) and the exact formula otherwise. */
DUST_HOT void rotate_into_plane(double *h, const double *n)
{
  const double len2 = dot3(h, h);
  const double inv_len2 = len2 > 0.0 ? 1.0 / len2 : 0.0;  // h = 0 (a new contact): s = 1, h stays 0
  const double hn = dot3(h, n);
  const double eps = hn * hn * inv_len2;
  double s = 1.0 + eps * (0.5 + 0.375 * eps);
  if (!(eps < 1e-5)) {
    const double new2 = len2 - hn * hn;
    s = new2 > 0.0 ? std::sqrt(len2 / new2) : 1.0;  // h along n: nothing left to rescale
  }
  for (int k = 0; k < 3; k++) h[k] = (h[k] - hn * n[k]) * s;
}

/* What a spring holds after it slips: TOTAL_RESET sets it to -out / k, so the capped force
   (damping included) is stored as elastic displacement; ELASTIC_RESET stores only the elastic
   part, -(out + c rate) / k (as LAMMPS GRANULAR's tangential models do). */
enum SpringReset { TOTAL_RESET = 0, ELASTIC_RESET = 1 };

/* A vector resistance (sliding force or rolling torque) in the tangent plane.
   static:  spring out = -k s - c rate, s += rate dt, |out| capped at the yield value;
            on yield the spring is reset (it slips) as `reset` says.
   kinetic: out = -yield * rate / max(|rate|, reg), which is the paper's -yield * unit(rate)
            whenever |rate| >= reg (Eqs. 9, 11 as written) and viscous below. */
DUST_HOT void vector_resistance(FrictionMode mode, double yield, double k, double c, SpringReset reset,
                                double reg, const double *rate, const double *n, double dt, bool update,
                                double *spring, double *out)
{
  if (mode == KINETIC) {
    const double speed2 = dot3(rate, rate);
    const double scale = speed2 > reg * reg ? yield / std::sqrt(speed2) : yield / reg;
    for (int c3 = 0; c3 < 3; c3++) out[c3] = -scale * rate[c3];
    return;
  }
  rotate_into_plane(spring, n);
  if (update)
    for (int c3 = 0; c3 < 3; c3++) spring[c3] += rate[c3] * dt;
  for (int c3 = 0; c3 < 3; c3++) out[c3] = -k * spring[c3] - c * rate[c3];
  const double mag2 = dot3(out, out);
  if (mag2 > yield * yield) {
    const double s = yield / std::sqrt(mag2);
    const double keep_damping = reset == ELASTIC_RESET ? c : 0.0;
    for (int c3 = 0; c3 < 3; c3++) {
      out[c3] *= s;
      if (update) spring[c3] = -(out[c3] + keep_damping * rate[c3]) / k;
    }
  }
}

/* The scalar version for twisting (a torque along n). */
DUST_HOT double scalar_resistance(FrictionMode mode, double yield, double k, double c, SpringReset reset,
                                  double reg, double rate, double dt, bool update, double *spring)
{
  if (mode == KINETIC) {
    const double speed = std::fabs(rate);
    return -yield * rate / (speed > reg ? speed : reg);
  }
  if (update) *spring += rate * dt;
  double out = -k * *spring - c * rate;
  if (std::fabs(out) > yield) {
    out = out > 0.0 ? yield : -yield;
    if (update) *spring = -(out + (reset == ELASTIC_RESET ? c * rate : 0.0)) / k;
  }
  return out;
}

}  // namespace dust

#endif
