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

/* What a deck sets with `pair_style gran model dust [keyword value ...]`. Each member is one
   keyword, declared (name, default, check) with the sub-model that uses it in the table
   SUB_MODELS of pair_gran_dust.cpp; settings() fills it from there. */
struct DustSettings {
  // material, used by every resistance
  double youngs_modulus, poisson_ratio, surface_energy, youngs_modulus_factor;
  // normal force (Eq. 6)
  double damping_a;
  // sliding (Eqs. 9-10), rolling (Eq. 11), twisting (Eq. 12): each on or off
  bool sliding, rolling, twisting;
  double rolling_yield_length;
  // the friction law of the three resistances
  int friction;                     // dust::FrictionMode
  int spring_reset;                 // dust::SpringReset
  double spring_damping;            // NaN when not given: = damping_a
  double tangential_youngs_factor;  // extra factor on Y in the yield values of Eqs. 9 and 12
  double kinetic_reg;               // regularisation factor of the kinetic mode (README)
  // the pair style's output
  bool energy, forces;
};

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

  // offsets into each pair's contact history, by the sub-model that owns them; the sub-model's
  // entry in SUB_MODELS (pair_gran_dust.cpp) gives each its size and LIGGGHTS name, and
  // settings() stops unless those entries cover 0 .. H_COUNT - 1 exactly once
  enum Slot {
    H_FD = 0,       // normal:   last step's damping force, attractive positive
    H_SLIDE = 1,    // sliding:  spring displacement (3)
    H_FS = 4,       //           last step's force on i (3)
    H_NXF = 7,      //           last step's n x F (3)
    H_ROLL = 10,    // rolling:  spring angle vector (3)
    H_TR = 13,      //           last step's torque on i (3)
    H_TWIST = 16,   // twisting: spring angle
    H_TT = 17,      //           last step's torque on i along n
    H_COUNT = 18
  };

 protected:
  void compute_force(int eflag, int vflag, int addflag) override;

 private:
  template <int MODE, int ENERGY, int UPDATE>
  void compute_impl();  // the contact loop (compute_force dispatches)
  bool state_columns_needed();  // E_POT, E_SPRING read on this step (compute_impl)
  void register_history();      // add_history_value for every slot (settings)

  DustSettings set_;
  dust::Material mat_;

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
