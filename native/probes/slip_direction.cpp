/* slip_direction: a sliding contact in steady slip whose contact velocity turns at a constant rate,
   stepped with the static law of dust_submodels.h (dust::Static<Reset>::vector) as the pair style steps it. Prints, after
   `time` seconds, the angle [rad] by which the friction force lags behind -v_t, and the fraction of
   steps on which the yield cap was active.

     slip_direction RESET DT TIME SPEED OMEGA STIFFNESS YIELD SPRING_A
       RESET: total | elastic;  DT, TIME [s];  SPEED [m/s];  OMEGA [rad/s] (turn rate of v_t);
       STIFFNESS [N/m];  YIELD [N];  SPRING_A [s] (c = k A)

   Used by tests/test_spring_reset.py; not part of the engine. */
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "../dust_submodels.h"

int main(int argc, char **argv)
{
  if (argc != 9) {
    std::fprintf(stderr, "usage: slip_direction RESET DT TIME SPEED OMEGA STIFFNESS YIELD SPRING_A\n");
    return 2;
  }
  const bool elastic = std::strcmp(argv[1], "elastic") == 0;
  const double dt = std::atof(argv[2]), time = std::atof(argv[3]), speed = std::atof(argv[4]);
  const double omega = std::atof(argv[5]), k = std::atof(argv[6]), yield = std::atof(argv[7]);
  const double c = k * std::atof(argv[8]);
  const dust::Vec3 n = {0.0, 0.0, 1.0};
  dust::Vec3 spring = {0.0, 0.0, 0.0}, out = {0.0, 0.0, 0.0}, rate = {0.0, 0.0, 0.0};
  const long steps = std::lround(time / dt);
  long capped = 0;
  for (long step = 1; step <= steps; step++) {
    const double angle = omega * (step - 0.5) * dt;  // the half-step velocity, as LIGGGHTS holds it
    rate.x = speed * std::cos(angle);
    rate.y = speed * std::sin(angle);
    out = elastic ? dust::Static<dust::ElasticReset>::vector<true>(yield, k, c, 0.0, rate, rate, n, dt, spring)
                  : dust::Static<dust::TotalReset>::vector<true>(yield, k, c, 0.0, rate, rate, n, dt, spring);
    if (std::fabs(std::sqrt(dust::dot(out, out)) - yield) < 1e-12 * yield) capped++;
  }
  // lag: the angle from -rate to out, positive when out trails behind the turning velocity
  const double back = std::atan2(-rate.y, -rate.x);
  double lag = back - std::atan2(out.y, out.x);
  while (lag > M_PI) lag -= 2.0 * M_PI;
  while (lag < -M_PI) lag += 2.0 * M_PI;
  std::printf("%.12g %.6f\n", lag, double(capped) / double(steps));
  return 0;
}
