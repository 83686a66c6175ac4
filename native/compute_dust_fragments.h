/* compute dust/fragments: the fragments of the current state, for the deck's stop rule and thermo.

   compute ID all dust/fragments cutoff D

   A global vector of 3: the number of fragments, N1 and N2 (grains in the largest and second
   largest fragment). Fragments are the connected components of the grains closer than D (the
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
  double values_[3];                  // n_fragments, N1, N2
  std::vector<double> local_x_, all_x_;
  std::vector<int> counts_, offsets_;
  std::vector<int64_t> pairs_, labels_, sizes_;
};

}  // namespace LAMMPS_NS

#endif
