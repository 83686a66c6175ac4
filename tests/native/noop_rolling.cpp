/* A reading added in one unit plus one table row: a no-op rolling law, run through the contact
   kernel of native/dust_submodels.h beside the stock readings on a block of random contacts.

   Prints one line per comparison, "NAME max_abs_difference", for tests/test_submodels.py:
     noop_vs_off_*      the no-op reading against the stock `off` reading (both: no rolling torque)
     noop_vs_static_*   against the default static-elastic reading, on what rolling cannot change
     noop_t_roll        the largest rolling torque of the no-op reading
     static_vs_off_t_i  how much rolling matters at all in this block (must be far from 0)
   Not part of the engine. */
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dust_submodels.h"

// the unit: a rolling law that exerts nothing and keeps no spring
struct NoopRolling {
  static const bool HAS_SPRING = false;
  static const bool KINETIC = false;
  template <bool UPDATE>
  static dust::Vec3 vector(double, double, double, double, const dust::Vec3 &, const dust::Vec3 &, const dust::Vec3 &,
                           double, dust::Vec3 &)
  {
    return dust::Vec3{0.0, 0.0, 0.0};
  }
  template <bool UPDATE>
  static double scalar(double, double, double, double, double, const dust::Vec3 &, double, double &) { return 0.0; }
};

namespace {

double uniform(double lo, double hi) { return lo + (hi - lo) * (std::rand() / (RAND_MAX + 1.0)); }

// the contacts' history and pending work, one array per slot (as the pair style keeps them)
double history[dust::history::COUNT][dust::BLOCK], pending[dust::N_WORK_CHANNELS][dust::BLOCK];

// a block of touching silica contacts near the equilibrium overlap, with random motion and springs
void fill(dust::ContactBlock &b, const dust::Params &p)
{
  for (int k = 0; k < dust::history::COUNT; k++) b.hist[k] = history[k];
  for (int ch = 0; ch < dust::N_WORK_CHANNELS; ch++) {
    b.pending[ch] = pending[ch];
    for (int c = 0; c < dust::BLOCK; c++) pending[ch][c] = 0.0;
  }
  const double r = 0.76e-6, delta0 = 0.478e-9;
  b.count = dust::BLOCK;
  b.nbroken = 0;
  for (int c = 0; c < b.count; c++) {
    const double rad_i = r * uniform(1.0, 1.0003), rad_j = r;
    const double dist = rad_i + rad_j - delta0 * uniform(0.5, 2.0);
    const dust::Vec3 dir = {uniform(-1, 1), uniform(-1, 1), uniform(0.5, 1)};
    const dust::Vec3 del = (dist / std::sqrt(dust::dot(dir, dir))) * dir;
    b.touching[c] = b.active[c] = 1.0;
    b.rsq[c] = dust::dot(del, del);
    b.rad_i[c] = rad_i;
    b.rad_j[c] = rad_j;
    b.mass_i[c] = b.mass_j[c] = 3.68e-15;
    b.del.put(c, del);
    b.v_rel.put(c, dust::Vec3{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)});
    b.w_rel.put(c, dust::Vec3{uniform(-3e8, 3e8), uniform(-3e8, 3e8), uniform(-3e8, 3e8)});
    b.lever_w.put(c, dust::Vec3{uniform(-100, 100), uniform(-100, 100), uniform(-100, 100)});
    for (int k = 0; k < dust::history::COUNT; k++) b.hist[k][c] = 0.0;
    for (int k = 0; k < 3; k++) {
      b.hist[dust::history::SLIDING + dust::SlidingSlots::SPRING + k][c] = uniform(-5e-9, 5e-9);
      b.hist[dust::history::ROLLING + dust::RollingSlots::SPRING + k][c] = uniform(-5e-3, 5e-3);
    }
    b.hist[dust::history::TWISTING + dust::TwistingSlots::SPRING][c] = uniform(-0.1, 0.1);
  }
  (void)p;
}

// what a run of the kernel leaves: the block, and the history and pending work it wrote
struct Result {
  dust::ContactBlock block;
  double history[dust::history::COUNT][dust::BLOCK], pending[dust::N_WORK_CHANNELS][dust::BLOCK];
};

void run(const dust::Reading &rolling, const dust::Params &p, Result &out)
{
  std::srand(7);
  dust::ContactBlock &b = out.block;
  fill(b, p);
  const dust::Reading *stock = dust::find_reading("static-elastic");
  const dust::Kernel kernel = dust::make_kernel(*stock, rolling, *stock, true, true, true, false);
  for (int part = 0; part < dust::N_KERNEL_PARTS; part++) kernel.pass[part](p, b);
  std::memcpy(out.history, history, sizeof(history));
  std::memcpy(out.pending, pending, sizeof(pending));
}

double max_diff(const double *a, const double *b, int n)
{
  double worst = 0.0;
  for (int k = 0; k < n; k++) worst = std::fmax(worst, std::fabs(a[k] - b[k]));
  return worst;
}

double max_diff3(const dust::Lanes3 &a, const dust::Lanes3 &b, int n)
{
  return std::fmax(max_diff(a.x, b.x, n), std::fmax(max_diff(a.y, b.y, n), max_diff(a.z, b.z, n)));
}

double max_diff_slots(const Result &a, const Result &b, int first, int count)
{
  double worst = 0.0;
  for (int k = first; k < first + count; k++) worst = std::fmax(worst, max_diff(a.history[k], b.history[k], dust::BLOCK));
  return worst;
}

}  // namespace

int main()
{
  dust::Params p;
  p.m.youngs = 27e9;
  p.m.poisson = 0.17;
  p.m.gamma = 0.05;
  p.m.damping_a = 0.5e-9;
  p.m.xi_yield = 3.2e-9;
  p.m.spring_a = 0.5e-9;
  p.m.derive();
  p.dt = 50e-12;
  p.quarter_dt = 0.25 * p.dt;
  p.kinetic_reg = 2.0;

  const dust::Reading noop_row = dust::reading<NoopRolling>("noop");  // the table row
  static Result noop_run, off_run, static_run;
  run(noop_row, p, noop_run);
  run(*dust::find_reading("off"), p, off_run);
  run(*dust::find_reading("static-elastic"), p, static_run);
  const dust::ContactBlock &noop = noop_run.block, &off = off_run.block, &stat = static_run.block;
  const int n = noop.count;
  std::printf("noop_vs_off_f_i %.17g\n", max_diff3(noop.f_i, off.f_i, n));
  std::printf("noop_vs_off_t_i %.17g\n", max_diff3(noop.t_i, off.t_i, n));
  std::printf("noop_vs_off_t_j %.17g\n", max_diff3(noop.t_j, off.t_j, n));
  std::printf("noop_vs_off_history %.17g\n", max_diff_slots(noop_run, off_run, 0, dust::history::COUNT));
  double work = 0.0;
  for (int ch = 0; ch < dust::N_WORK_CHANNELS; ch++)
    work = std::fmax(work, max_diff(noop_run.pending[ch], off_run.pending[ch], n));
  std::printf("noop_vs_off_channels %.17g\n", work);
  std::printf("noop_vs_static_f_i %.17g\n", max_diff3(noop.f_i, stat.f_i, n));
  std::printf("noop_vs_static_sliding_history %.17g\n",
              max_diff_slots(noop_run, static_run, dust::history::SLIDING, dust::SlidingSlots::SIZE));
  std::printf("noop_vs_static_twisting_history %.17g\n",
              max_diff_slots(noop_run, static_run, dust::history::TWISTING, dust::TwistingSlots::SIZE));
  double t_roll = 0.0;
  for (int c = 0; c < n; c++) t_roll = std::fmax(t_roll, std::sqrt(dust::dot(noop.t_roll.at(c), noop.t_roll.at(c))));
  std::printf("noop_t_roll %.17g\n", t_roll);
  std::printf("static_vs_off_t_i %.17g\n", max_diff3(stat.t_i, off.t_i, n));
  std::printf("history_slots %d\n", dust::history::COUNT);
  return 0;
}
