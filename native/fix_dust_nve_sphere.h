/* fix nve/sphere/dust: velocity-Verlet for finite spheres, vectorised across the grains.

   The same step as LIGGGHTS's fix nve/sphere (whose checks and settings it inherits), evaluated in the
   same order with the same operations, so it gives bit-identical trajectories
   (tests/test_integrator.py runs both):
     half step:  v += (dt/2) / m * f,         omega += (dt/2) / (I/(m r^2)) / (r^2 m) * torque,
     full step:  x += dt * v  (after the first half step only),
   with I = 2/5 m r^2 for a solid sphere. nve/sphere loops over the grains one at a time through
   LIGGGHTS's double** arrays; here the loop runs over the contiguous per-atom storage (atom i at 3 i),
   eight grains per vector instruction where the machine has them, which is what makes it faster
   (benchmarks/engine_throughput.py). Only what a dust deck uses is supported: three dimensions, no
   dipoles, no added fluid mass (the deck is refused otherwise). */

#ifdef FIX_CLASS
#else

#ifndef FIX_DUST_NVE_SPHERE_H
#define FIX_DUST_NVE_SPHERE_H

#include "fix_nve_sphere.h"

namespace LAMMPS_NS {

class FixDustNVESphere : public FixNVESphere {
 public:
  FixDustNVESphere(class LAMMPS *lmp, int narg, char **arg);
  static Fix *creator(class LAMMPS *lmp, int narg, char **arg) { return new FixDustNVESphere(lmp, narg, arg); }

  void init() override;
  void initial_integrate(int vflag) override;
  void final_integrate() override;

 private:
  template <bool WHOLE_GROUP, bool MOVE>
  void half_step();
};

}  // namespace LAMMPS_NS

#endif
#endif
