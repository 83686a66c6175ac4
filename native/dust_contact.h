/* The adhesive granular contact law of Umstaetter & Urbassek (2021), paper Eqs. 1-12.

   Pure arithmetic on plain doubles: no LIGGGHTS type appears here, so every equation of the
   paper sits in exactly one visible place below. The sub-models (dust_submodels.h) apply these
   pieces to a block of contacts, one contact per vector lane: every function here works on one
   contact and has no branch that the compiler cannot turn into a select.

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

// the pieces of the contact loop, inlined into the vectorised loops over a block of contacts
#define DUST_HOT inline __attribute__((always_inline))

struct Vec3 {
  double x, y, z;
};
DUST_HOT Vec3 operator+(const Vec3 &a, const Vec3 &b) { return Vec3{a.x + b.x, a.y + b.y, a.z + b.z}; }
DUST_HOT Vec3 operator-(const Vec3 &a, const Vec3 &b) { return Vec3{a.x - b.x, a.y - b.y, a.z - b.z}; }
DUST_HOT Vec3 operator*(double s, const Vec3 &a) { return Vec3{s * a.x, s * a.y, s * a.z}; }
DUST_HOT double dot(const Vec3 &a, const Vec3 &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
DUST_HOT Vec3 cross(const Vec3 &a, const Vec3 &b)
{
  return Vec3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
DUST_HOT Vec3 select(bool keep_a, const Vec3 &a, const Vec3 &b)
{
  return Vec3{keep_a ? a.x : b.x, keep_a ? a.y : b.y, keep_a ? a.z : b.z};
}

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
  double sliding_k_per_a;       // 8 G / (2 (2 - nu))         Mindlin k_s = 8 a G / (2 (2 - nu))   (or critical_sliding_k_per_a,
  double twisting_k_per_a3;     // (8/3) G                    Lubkin kappa_t = (8/3) G a^3         critical_twisting_k_per_a3;
                                //                            each times its deck factor: pair_gran_dust.cpp)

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

/* ---- geometry: Eqs. 1-5, 7, 8 -------------------------------------------------- */

DUST_HOT double contact_r(double rad_i, double rad_j) { return 2.0 * rad_i * rad_j / (rad_i + rad_j); }  // the paper's r, 2 R*
DUST_HOT double overlap(double rad_i, double rad_j, double dist) { return rad_i + rad_j - dist; }  // Eq. 1: delta = 2r - |x_i - x_j|
DUST_HOT double contact_radius(double r_c, double delta) { return std::sqrt(0.5 * r_c) * std::sqrt(delta); }  // Eq. 2: a = sqrt(delta r / 2)
// Eq. 4: v_c = v_i - v_j - (r_i w_i + r_j w_j) x n, with lever_w = r_i w_i + r_j w_j
DUST_HOT Vec3 contact_velocity(const Vec3 &v_rel, const Vec3 &lever_w, const Vec3 &n) { return v_rel - cross(lever_w, n); }
DUST_HOT Vec3 tangential_part(const Vec3 &v, double v_n, const Vec3 &n) { return v - v_n * n; }  // Eq. 5 (t = v_t / |v_t|), Eq. 8 for omega

/* ---- normal force: Eq. 6 and its potential ---------------------------------------
   F_n = 2 pi gamma r - (2/3) M sqrt(r delta / 2) (delta + A d(delta)/dt), positive = attractive.
   The paper's v_n enters as the approach rate d(delta)/dt = -v_n, so the damping term always
   opposes the normal motion (it dissipates). The conservative part derives from
   U(delta) = (4/15) M sqrt(r/2) delta^(5/2) - 2 pi gamma r delta, U(0) = 0. */
DUST_HOT double adhesion_force(const Material &m, double r_c) { return m.adhesion_per_r * r_c; }  // 2 pi gamma r
DUST_HOT double normal_stiffness(const Material &m, double a) { return m.normal_per_a * a; }      // (2/3) M sqrt(r delta / 2)
DUST_HOT double normal_elastic(double adhesion, double stiffness, double delta) { return adhesion - stiffness * delta; }  // Eq. 6, elastic + adhesive
DUST_HOT double normal_damping(const Material &m, double stiffness, double v_n)
{
  const double ddelta_dt = -v_n;
  return -stiffness * m.damping_a * ddelta_dt;  // Eq. 6, A term
}
DUST_HOT double normal_potential(const Material &m, double a, double delta, double adhesion)
{
  return m.potential_per_a * a * delta * delta - adhesion * delta;  // (4/15) M sqrt(r/2) delta^(5/2) = (4/15) M a delta^2
}

/* ---- yield values: Eqs. 9, 11, 12 -------------------------------------------------- */
DUST_HOT double sliding_yield(const Material &m, double a)
{
  return m.sliding_yield_per_a2 * a * a;               // Eq. 9: F_y = Y / (4 (1 + nu)) pi a^2
}
DUST_HOT double rolling_yield(const Material &m, double r_c)
{
  return m.rolling_yield_per_r * r_c * m.xi_yield;     // Eq. 11: tau_y = 4 pi gamma r xi_yield
}
DUST_HOT double twisting_yield(const Material &m, double a)
{
  return m.twisting_yield_per_a3 * a * a * a;          // Eq. 12: tau_y = (2/3) Y / (1 + nu) a^3 / pi
}

/* ---- static-mode spring stiffnesses (documented in native/README.md) ---------------
   sliding:  Mindlin's tangential stiffness of two like spheres, k_s = 8 a G / (2 (2 - nu)).
   rolling:  kappa_r = yield torque / yield angle, the yield angle being xi_yield / R*
             (Dominik & Tielens 1995: the rolling displacement is R* times the angle).
   twisting: the no-slip torsional stiffness of a circular contact between two like
             bodies (Lubkin 1951), kappa_t = (8/3) G a^3.
   The deck may replace the sliding and twisting ones by the critical-displacement springs below
   (`sliding_stiffness critical`, `twisting_stiffness critical`) and scale either by a factor
   (`sliding_stiffness_factor`, `twisting_stiffness_factor`): the paper gives the yield values only. */
DUST_HOT double sliding_stiffness(const Material &m, double a) { return m.sliding_k_per_a * a; }
DUST_HOT double rolling_stiffness(const Material &m, double r_c) { return rolling_yield(m, r_c) * (r_c / 2.0) / m.xi_yield; }
DUST_HOT double twisting_stiffness(const Material &m, double a) { return m.twisting_k_per_a3 * a * a * a; }

/* The alternative stiffnesses: the springs of Wada et al. (2007, ApJ 661, 320) as Seizinger et al.
   (2012, A&A 541, A59) implement them (public: Lumajord/DustSimulation), which slip at fixed critical
   displacements: sliding xi_crit = (2 - nu) a / (16 pi), twisting 1 / (16 pi) rad (rolling: xi_yield,
   which is already our rolling spring's). Here each spring is made to reach its yield value of
   Eqs. 9, 12 there, k = F_yield / xi_crit (DustSimulation takes a at the equilibrium overlap, we the
   contact's own a); both stay proportional to a and a^3, so they are prefactors like the defaults:
     sliding:  k = (Y pi a^2 / (4 (1 + nu))) 16 pi / ((2 - nu) a) = 2 pi^2 x Mindlin's k_s
     twisting: kappa = ((2/3) Y a^3 / ((1 + nu) pi)) 16 pi         = 8 x Lubkin's kappa_t
   (with tangential_youngs_factor in the yield values, the springs still slip at xi_crit). */
inline double critical_sliding_k_per_a(const Material &m) { return m.sliding_yield_per_a2 * 16.0 * M_PI / (2.0 - m.poisson); }
inline double critical_twisting_k_per_a3(const Material &m) { return m.twisting_yield_per_a3 * 16.0 * M_PI; }

/* Keep a history vector in the tangent plane: drop its normal part, keep its length.
   The length-preserving factor is s = |h| / |h - (h.n) n| = 1 / sqrt(1 - eps), eps = (h.n)^2 / |h|^2.
   The normal part gained in one step is tiny, so s is the expansion 1 + eps/2 + 3 eps^2/8 whenever
   eps < 1e-5 (the first term left out, 5 eps^3/16 < 3.2e-16, is below rounding) and the exact formula
   otherwise; both are evaluated and one is selected, so the vector lanes never branch. */
DUST_HOT Vec3 rotate_into_plane(const Vec3 &h, const Vec3 &n)
{
  const double len2 = dot(h, h);
  const double inv_len2 = len2 > 0.0 ? 1.0 / len2 : 0.0;  // h = 0 (a new contact): s = 1, h stays 0
  const double hn = dot(h, n);
  const double eps = hn * hn * inv_len2;
  const double series = 1.0 + eps * (0.5 + 0.375 * eps);
  const double new2 = len2 - hn * hn;
  const double exact = new2 > 0.0 ? std::sqrt(len2 / new2) : 1.0;  // h along n: nothing left to rescale
  const double s = eps < 1e-5 ? series : exact;
  return s * (h - hn * n);
}

/* ---- the friction laws of the resistances (the readings, dust_submodels.h) --------
   kinetic: out = -yield * rate / max(|rate|, reg), which is the paper's -yield * unit(rate)
            whenever |rate| >= reg (Eqs. 9, 11, 12 as written) and viscous below.
   static:  spring out = -k s - c rate, s += rate dt, |out| capped at the yield value; when
            capped the spring slips and is reset to what the reading keeps:
            total reset   s = -out / k (the damping part of the capped force kept as displacement),
            elastic reset s = -(out + c rate) / k (the elastic part only, as LAMMPS GRANULAR's
            tangential models do);
            history reset (LIGGGHTS-PUBLIC 3.8, tangential_model_history.h): the yield test takes
            the elastic force -k s alone; slipping, out = yield (-k s)/|k s| (the capped spring, no
            dashpot) and s = -out / k; sticking, out = -k s - c rate (the dashpot acts only then).
   cdt:     one torque along the whole relative angular velocity w = w_i - w_j (LIGGGHTS-PUBLIC 3.8,
            rolling_model_cdt.h with torsionTorque on: the torque -T w/|w| is not projected onto
            the tangent plane, and is 0 at w = 0): here each resistance keeps its yield value of
            Eq. 11 or 12 and acts along its own part of w over the whole |w|,
            rolling -tau_roll w_roll/|w|, twisting -tau_twist (w.n)/|w| along n; no regularisation. */
DUST_HOT Vec3 kinetic_vector(double yield, double reg, const Vec3 &rate)
{
  const double speed2 = dot(rate, rate);
  const double scale = yield / (speed2 > reg * reg ? std::sqrt(speed2) : reg);
  return (-scale) * rate;
}
DUST_HOT double kinetic_scalar(double yield, double reg, double rate)
{
  const double speed = std::fabs(rate);
  return -yield * rate / (speed > reg ? speed : reg);
}

DUST_HOT Vec3 cdt_vector(double yield, const Vec3 &part, const Vec3 &whole)
{
  const double spin2 = dot(whole, whole);
  const double scale = spin2 > 0.0 ? yield / std::sqrt(spin2) : 0.0;
  return (-scale) * part;
}
DUST_HOT double cdt_scalar(double yield, double part, const Vec3 &whole)
{
  const double spin2 = dot(whole, whole);
  const double scale = spin2 > 0.0 ? yield / std::sqrt(spin2) : 0.0;
  return -scale * part;
}

// the spring force before the cap
DUST_HOT Vec3 spring_force(double k, double c, const Vec3 &spring, const Vec3 &rate) { return (-k) * spring - c * rate; }

}  // namespace dust

#endif
