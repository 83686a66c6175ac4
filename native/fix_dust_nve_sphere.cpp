/* fix nve/sphere/dust: see fix_dust_nve_sphere.h. */

#include "fix_dust_nve_sphere.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "group.h"

using namespace LAMMPS_NS;

namespace {
const double SPHERE_INERTIA = 0.4;  // I = 2/5 m r^2
}

FixDustNVESphere::FixDustNVESphere(LAMMPS *lmp, int narg, char **arg) : FixNVESphere(lmp, narg, arg)
{
  if (extra != 0 || useAM_) error->all(FLERR, "fix nve/sphere/dust: no 'update' options (dipoles, added mass)");
}

void FixDustNVESphere::init()
{
  FixNVESphere::init();
  if (domain->dimension != 3) error->all(FLERR, "fix nve/sphere/dust: three dimensions only");
}

/* Half a step of v and omega for every grain of the group, and (MOVE) the full step of x after it.
   WHOLE_GROUP: the fix's group is every atom, so no grain's mask need be read. A grain outside the
   group keeps its values: the new ones are computed for every lane and the old ones selected back. */
template <bool WHOLE_GROUP, bool MOVE>
void FixDustNVESphere::half_step()
{
  double *__restrict x = atom->x[0];  // LIGGGHTS's per-atom arrays are contiguous: atom i at 3 i
  double *__restrict v = atom->v[0];
  double *__restrict omega = atom->omega[0];
  const double *__restrict f = atom->f[0];
  const double *__restrict torque = atom->torque[0];
  const double *__restrict radius = atom->radius;
  const double *__restrict rmass = atom->rmass;
  const int *__restrict mask = atom->mask;
  const int bit = groupbit;
  const int nlocal = igroup == atom->firstgroup ? atom->nfirst : atom->nlocal;
  const double dt_half = dtf, dt_full = dtv;
  const double dt_half_rotate = dt_half / SPHERE_INERTIA;
#pragma omp simd
  for (int i = 0; i < nlocal; i++) {
    const bool moves = WHOLE_GROUP || (mask[i] & bit);
    const double per_mass = dt_half / rmass[i];
    const double per_inertia = dt_half_rotate / (radius[i] * radius[i] * rmass[i]);
    for (int d = 0; d < 3; d++) {
      const double v_new = v[3 * i + d] + per_mass * f[3 * i + d];
      const double omega_new = omega[3 * i + d] + per_inertia * torque[3 * i + d];
      v[3 * i + d] = moves ? v_new : v[3 * i + d];
      omega[3 * i + d] = moves ? omega_new : omega[3 * i + d];
      if (MOVE) x[3 * i + d] = moves ? x[3 * i + d] + dt_full * v_new : x[3 * i + d];
    }
  }
}

void FixDustNVESphere::initial_integrate(int)
{
  if (igroup == 0) half_step<true, true>();  // group "all"
  else half_step<false, true>();
}

void FixDustNVESphere::final_integrate()
{
  if (igroup == 0) half_step<true, false>();
  else half_step<false, false>();
}
