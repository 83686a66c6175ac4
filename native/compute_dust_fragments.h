/* compute dust/fragments: the fragments of the current state, for the deck's stop rule and thermo.

   compute ID all dust/fragments cutoff D

   A global vector of 5: the number of fragments, N1 and N2 (grains in the largest and second
   largest fragment), and the internal kinetic energy [J] of each of those two: the kinetic energy in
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

 private:
  double cutoff_;
  double values_[5];                  // n_fragments, N1, N2, E_int of the largest two [J]
  std::vector<double> local_, all_;   // per grain: x (3), v (3), omega (3), radius, mass
  std::vector<double> all_x_;
  std::vector<int> counts_, offsets_;
  std::vector<int64_t> pairs_, labels_, sizes_;

  double internal_energy(int64_t label) const;  // of fragment `label`, from all_ and labels_
};

}  // namespace LAMMPS_NS

#endif
