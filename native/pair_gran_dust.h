/* pair_style gran model dust: the adhesive contact law of dust_contact.h as a LIGGGHTS
   granular pair style, with per-atom energy-channel accumulators.

   Derived from LIGGGHTS's PairGran (contact history that survives reneighbouring and MPI
   exchange) and compiled against Debian's libliggghts-dev; the driver (main.cpp) registers
   it under the name "gran", which this LIGGGHTS's fix contacthistory requires.
   Deck syntax, keywords and the channel definitions: native/README.md. */

#ifndef PAIR_GRAN_DUST_H
#define PAIR_GRAN_DUST_H

#include <vector>

#include "pair_gran.h"
#include "dust_contact.h"

namespace LAMMPS_NS {

class PairGranDust : public PairGran {
 public:
  PairGranDust(class LAMMPS *);
  ~PairGranDust() override;

  static Pair *creator(class LAMMPS *lmp) { return new PairGranDust(lmp); }

  void settings(int narg, char **arg) override;
  void init_style() override;
  bool contact_match(const std::string mtype, const std::string model) override;
  int64_t hashcode() override;
  double stressStrainExponent() override { return 1.5; }
  void *extract(const char *str, int &dim) override;

  // column (1-based in a deck) of each quantity in the per-atom fix dust_energy
  enum Column { W_FN = 0, W_FS, W_TR, W_TS, W_TT, E_POT, E_SPRING, NCOLUMNS };

 protected:
  void compute_force(int eflag, int vflag, int addflag) override;

 private:
  template <int MODE, int ENERGY, int UPDATE>
  void compute_impl();  // the contact loop (compute_force dispatches)
  bool state_columns_needed();  // E_POT, E_SPRING read on this step (compute_impl)

  dust::Material mat_;
  dust::FrictionMode mode_;
  bool sliding_on_, rolling_on_, twisting_on_, energy_on_, forces_on_;
  double kinetic_reg_;   // regularisation factor of the kinetic mode (README)
  dust::SpringReset spring_reset_;      // what a slipping spring keeps

  // history slots (offsets into each pair's history)
  enum Slot {
    H_SLIDE = 0,     // sliding spring displacement (3)
    H_ROLL = 3,      // rolling spring angle vector (3)
    H_TWIST = 6,     // twisting spring angle (1)
    H_FD = 7,        // last step's normal damping force, attractive positive (1)
    H_FS = 8,        // last step's sliding force on i (3)
    H_NXF = 11,      // last step's n x F_slid (3)
    H_TR = 14,       // last step's rolling torque on i (3)
    H_TT = 17,       // last step's twisting torque on i along n (1)
    H_COUNT = 18
  };

  // contact loop scratch (compute_impl's pass 1): a pair that needs work this step
  struct WorkPair {
    int i, j, jj;   // grain i, neighbour j, j's index in i's neighbour list (and history)
    bool touching;  // delta > 0 (Eq. 1); else a contact that broke this step
    double r, rinv; // |x_i - x_j| and its reciprocal
  };
  std::vector<WorkPair> work_;
  class FixPropertyAtom *fix_energy_;
  bool settings_done_;
};

}  // namespace LAMMPS_NS

#endif
