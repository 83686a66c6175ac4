/* compute dust/fragments: the fragments of the current state, for the deck's stop rule and thermo.

   compute ID all dust/fragments cutoff D [departures_every N]

   A global vector of 14: the number of fragments, N1 and N2 (grains in the largest and second
   largest fragment), the internal kinetic energy [J] of each of those two, the number of grains
   that have left for good, their kinetic energy [J] (translational and rotational) and the sums
   over them of the 7 columns of fix dust_energy (w_fn w_fs w_tr w_ts w_tt e_pot e_spring [J]; 0
   when the pair style keeps no energy channels), which the deck banks before deleting them; and a
   per-atom vector, 1 for a grain that has left for good, else 0 (the deck deletes those grains and
   banks their energy; computed with the global vector, so it is current whenever that is). The
   departures are looked for only on steps that are multiples of N (the deck's checks; 0, the
   default: never), and count 0 on other steps: thermo invokes the compute far more often.

   A grain has left for good when it is a fragment of its own (a monomer: no grain within D, so no
   contact and no stored energy) and no other fragment can reach it on straight-line motion: for every
   other fragment g, with centre of mass c_g, velocity u_g, bounding radius R_g (the largest
   |x_i - c_g| + r_i) and spread speed e_g (the largest |v_i - u_g| of its grains, which bounds how
   fast any of its grains can move away from c_g while nothing hits it), the gap |c - c_g| exceeds
   R_g + r + D, and the grain recedes from c_g at least as fast as e_g (a.b/|a| >= e_g, a = c - c_g,
   b = u - u_g). Then |a + b t| >= |a| + (a.b/|a|) t keeps the grain beyond every grain of g for all
   t >= 0: it never touches anything again, and its state is final.

   The internal energy of the two largest fragments is the kinetic energy in
   the fragment's centre-of-mass frame, translational and rotational, less that of its rigid rotation
   (L . Omega / 2, Omega = J^-1 L; dustcampaign.settle.internal_energy is the same in Python). Fragments are the connected components of the grains closer than D (the
   deck passes (r_i + r_j)(1 + tol) with the tolerance of dustcampaign.fragments, so the engine
   and the analysis of a frame agree). Every rank gathers all positions and finds the components
   with contact_graph.cpp, the same routine libdustgraph.so gives the analysis. */

#ifndef COMPUTE_DUST_FRAGMENTS_H
#define COMPUTE_DUST_FRAGMENTS_H

#include <cstdint>
#include <vector>

#include "compute.h"

namespace LAMMPS_NS {

class ComputeDustFragments : public Compute {
 public:
  ComputeDustFragments(class LAMMPS *lmp, int &iarg, int narg, char **arg);
  ~ComputeDustFragments() override;

  static Compute *creator(class LAMMPS *lmp, int iarg, int narg, char **arg) {
    return new ComputeDustFragments(lmp, iarg, narg, arg);
  }

  void init() override {}
  void compute_vector() override;
  void compute_peratom() override;

 private:
  double cutoff_;
  long departures_every_;             // look for departed grains on multiples of this step (0: never)
  // n_fragments, N1, N2, E_int of the largest two [J], departed count, their E_kin [J], their dust_energy [J]
  double values_[14];
  int nmax_;                          // rows of vector_atom
  std::vector<double> local_, all_;   // per grain: x (3), v (3), omega (3), radius, mass
  std::vector<double> all_x_;
  std::vector<int> counts_, offsets_;
  std::vector<int64_t> pairs_, labels_, sizes_;

  std::vector<double> departed_;      // per gathered grain: 1 when it has left for good

  double internal_energy(int64_t label) const;  // of fragment `label`, from all_ and labels_
  void find_departed(int64_t n_fragments);        // fills departed_ and values_[5], values_[6]
  void bank_departed_channels(int nlocal);        // values_[7..13]: this rank's departed grains, summed
};

}  // namespace LAMMPS_NS

#endif
