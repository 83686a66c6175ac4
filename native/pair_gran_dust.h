/* pair_style gran model dust: the adhesive contact law of dust_contact.h as a LIGGGHTS
   granular pair style, with per-atom energy-channel accumulators.

   Derived from LIGGGHTS's PairGran (contact history that survives reneighbouring and MPI
   exchange) and compiled against Debian's libliggghts-dev; the driver (main.cpp) registers
   it under the name "gran", which this LIGGGHTS's fix contacthistory requires.
   Deck syntax, keywords and the channel definitions: native/README.md. */

#ifndef PAIR_GRAN_DUST_H
#define PAIR_GRAN_DUST_H

#include <cstdio>
#include <vector>

#include "pair_gran.h"
#include "dust_submodels.h"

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
  // the friction law of the three resistances (the reading of each: dust_submodels.h)
  int friction;                     // of sliding (and of the torques when AS_SLIDING): FRICTION_STATIC or _KINETIC
  int rolling_twisting_friction;    // FRICTION_AS_SLIDING, FRICTION_STATIC, FRICTION_KINETIC or FRICTION_CDT
  int spring_reset;                 // RESET_TOTAL, RESET_ELASTIC or RESET_HISTORY
  // the static springs' stiffnesses (dust_contact.h): the default or the critical-displacement one, times a factor
  int sliding_stiffness, twisting_stiffness;  // STIFFNESS_ELASTIC (Mindlin, Lubkin) or STIFFNESS_CRITICAL
  double sliding_stiffness_factor, twisting_stiffness_factor;
  double spring_damping;            // NaN when not given: = damping_a
  double tangential_youngs_factor;  // extra factor on Y in the yield values of Eqs. 9 and 12
  double kinetic_reg;               // regularisation factor of the kinetic mode (README)
  // the pair style's output
  bool energy, forces, profile;
};
enum { FRICTION_STATIC = 0, FRICTION_KINETIC = 1, FRICTION_CDT = 2, FRICTION_AS_SLIDING = 3 };
enum { RESET_TOTAL = 0, RESET_ELASTIC = 1, RESET_HISTORY = 2 };
enum { STIFFNESS_ELASTIC = 0, STIFFNESS_CRITICAL = 1 };

class PairGranDust : public PairGran {
 public:
  PairGranDust(class LAMMPS *);
  ~PairGranDust() override;

  static Pair *creator(class LAMMPS *lmp) { return new PairGranDust(lmp); }
  static void print_keywords(FILE *out);  // the deck keywords of every sub-model, as JSON (liggghts-dust --dust-keywords)

  void settings(int narg, char **arg) override;
  void init_style() override;
  bool contact_match(const std::string mtype, const std::string model) override;
  int64_t hashcode() override;
  double stressStrainExponent() override { return 1.5; }
  void *extract(const char *str, int &dim) override;

  // the contacts' history into LIGGGHTS's neighbour-list history, and their pending work into the
  // energy columns (fix dust/history calls it before LIGGGHTS reads them); false: nothing to store
  bool store_history();

 protected:
  void compute_force(int eflag, int vflag, int addflag) override;

 private:
  bool state_columns_needed();  // E_POT, E_SPRING read on this step (compute_force)
  void register_history();      // add_history_value for every unit's slots (settings)
  void load_contacts();         // after a neighbour-list build: LIGGGHTS's history into the slots
  void walk();                  // this step's new contacts, among the pairs without a slot
  int new_slot(int i, int j, int pair);
  template <class Visit>
  void for_each_pair_history(Visit visit);  // each neighbour pair's LIGGGHTS flag and history
  void gather(int first, int count, bool kinetic);  // slots first .. first + count - 1 into block_
  void scatter(int first, bool state);              // block_'s forces back; broken contacts freed
  void pay_pending(int slot, double **energy, int nlocal);  // a slot's pending work to its grains
  void print_profile();

  DustSettings set_;
  dust::Params params_;
  const dust::Reading *sliding_, *rolling_, *twisting_;  // each resistance's reading (SUB_MODELS)

  /* The contacts between two neighbour-list builds: slot s holds one pair's history, element s of
     the array of each history slot (hist_), and the work it owes its grains (pending_). Slots are
     loaded from LIGGGHTS's history in neighbour-list order after each build; a new contact takes a
     free slot, a broken one frees its slot. */
  struct ContactSlot {
    int i, j;  // grain i, neighbour j
    int pair;  // the pair's index in the neighbour list (slot_of_pair_)
  };
  enum { UNUSED = -1, BROKEN = 0, TOUCHING = 1 };
  std::vector<ContactSlot> slots_;
  std::vector<int> slot_state_;    // UNUSED, BROKEN (this step) or TOUCHING
  std::vector<int> free_slots_;
  std::vector<int> slot_of_pair_;  // per neighbour pair (neighbour-list order): its slot, or UNUSED
  std::vector<double> hist_;       // dust::history::COUNT arrays of capacity_ elements
  std::vector<double> pending_;    // dust::N_WORK_CHANNELS arrays of capacity_ elements
  /* The neighbour pairs without a slot, in neighbour-list order: the only pairs the walk looks at
     (a pair with a slot is measured by the gather, which finds it touching or broken). A pair whose
     contact broke joins them at the next walk (freed_), one that starts to touch leaves them. */
  struct Candidate {
    int pair, i, j;
  };
  std::vector<Candidate> candidates_, freed_, merged_;
  int nslots_, capacity_;
  bigint loaded_calls_, loaded_lastcall_;  // neighbor->ncalls and ->lastcall when the slots were loaded
  bool dirty_;                     // the slots hold what LIGGGHTS's history does not

  dust::ContactBlock block_;
  class FixPropertyAtom *fix_energy_;
  bool settings_done_;

  // `profile on`: time stamp counter ticks per part of the loop, and the contact-steps they cover
  enum { NEIGHBOUR_WALK = dust::N_KERNEL_PARTS, GATHER, SCATTER, N_PARTS };
  double profile_ticks_[N_PARTS];
  double profile_contacts_, profile_calls_, profile_state_calls_;
  double profile_wall_ns_, profile_wall_ticks_;
};

}  // namespace LAMMPS_NS

#endif
