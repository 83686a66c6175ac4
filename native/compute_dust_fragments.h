/* compute dust/fragments: the fragments of the current state, for the deck's stop rule and thermo,
   and the fragments that have left for good, which the deck may take out of the integration.

   compute ID all dust/fragments cutoff D [departures_every N] [departure_energy E]

   Fragments are the connected components of the grains closer than D (the deck passes
   (r_i + r_j)(1 + tol) with the tolerance of dustcampaign.engine.contact_graph.DEFAULT_TOL, so the engine and the analysis
   of a frame agree). Every rank gathers all positions and finds the components with
   contact_graph.cpp, the same routine libdustgraph.so gives the analysis.

   A global vector of 7 + dust::N_CHANNELS (dust_channels.h):
     1 the number of fragments, 2-3 N1 and N2 (grains in the largest and second largest fragment),
     4-5 the internal kinetic energy [J] of each of those two: the kinetic energy in the fragment's
         centre-of-mass frame, translational and rotational, less that of its rigid rotation
         (L . Omega / 2, Omega = J^-1 L; dustcampaign.analysis.settle.internal_energy in Python),
     6 the number of grains that have left for good on this step, 7 their kinetic energy [J]
       (translational and rotational), 8 on the sums over them of the columns of fix dust_energy
       (w_fn w_fs w_tr w_ts w_tt e_pot e_spring [J]; 0 without energy channels);
   and a per-atom vector: 1 for a grain that has left for good on this step, else 0 (computed with
   the global vector, so it is current whenever that is).

   Departures are looked for only on steps that are multiples of N (the deck's checks; 0, the default:
   never); thermo invokes the compute far more often. With departures_every the compute takes it that
   the deck deletes the grains it flags (collision.lmp.j2 does, at once): the fragments they formed
   still count in 1-5, with the size and internal energy they left with.

   A fragment f has left for good (dustcampaign.analysis.departure, the same rule in numpy) when
     - it is smaller than the second largest fragment (the largest two never leave; neither does any
       fragment as large as the second),
     - its internal energy is at most E (departure_energy [J], default 0: only monomers, whose
       internal energy is 0; the deck passes one contact's E_break, so that it cannot break up), and
     - no other fragment g can reach it on straight-line motion: with centres of mass c, velocities u,
       bounding radii R (the largest |x_i - c| + r_i) and spread speeds e (the largest
       |v_i - u - Omega x (x_i - c)| of a fragment's grains, Omega its rigid rotation), min over t >= 0 of |a + b t| - (e_f + e_g) t exceeds R_f + R_g + D
       (a = c_f - c_g, b = u_f - u_g): while no grain moves faster relative to its fragment than the
       fastest does now, the two spheres that hold the fragments' grains never come within D. */

#ifndef COMPUTE_DUST_FRAGMENTS_H
#define COMPUTE_DUST_FRAGMENTS_H

#include <cstdint>
#include <vector>

#include "compute.h"
#include "dust_channels.h"
#include "lmptype.h"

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
  struct Fragment {
    int64_t size = 0;
    double mass = 0.0, centre[3] = {0.0, 0.0, 0.0}, velocity[3] = {0.0, 0.0, 0.0};
    double reach = 0.0;     // bounding radius about the centre [m]
    double turn[3] = {0.0, 0.0, 0.0};  // rigid angular velocity J^-1 L [1/s]
    double spread = 0.0;    // largest speed of a grain relative to the rigid motion [m/s]
    double internal = 0.0;  // internal kinetic energy [J]
  };

  double cutoff_;
  long departures_every_;    // look for departed fragments on multiples of this step (0: never)
  double departure_energy_;  // the most internal energy a departing fragment may hold [J]
  // the vector's layout: the fragment and departure values, then one sum per energy channel
  enum { DEPARTED_CHANNELS = 7, N_VALUES = DEPARTED_CHANNELS + dust::N_CHANNELS };
  double values_[N_VALUES];
  int nmax_;                 // rows of vector_atom
  bigint last_departure_step_;
  std::vector<Fragment> left_;     // the two largest fragments that have left, as they left
  int64_t n_left_;                 // fragments that have left
  std::vector<Fragment> pending_;  // flagged on the last departure step, not yet seen deleted
  bigint pending_grains_;          // their grains
  bigint natoms_at_flag_;          // atoms when they were flagged

  std::vector<double> local_, all_;  // per grain: x (3), v (3), omega (3), radius, mass
  std::vector<double> all_x_;
  std::vector<int> counts_, offsets_;
  std::vector<int64_t> pairs_, labels_;
  std::vector<Fragment> fragments_;
  std::vector<char> departing_;  // per fragment

  void gather();
  int64_t find_fragments();                // labels_, returns their number
  void measure_fragments(int64_t count);   // fragments_
  void find_departures(int64_t first, int64_t second);  // departing_, values_[5], values_[6], left_
  void commit_pending();  // pending_ into left_ once the deck has deleted exactly their grains
  void bank_departed_channels(int nlocal);  // values_[DEPARTED_CHANNELS..]: this rank's departed grains, summed
};

}  // namespace LAMMPS_NS

#endif
