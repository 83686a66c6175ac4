/* fix dust/history: hands the dust pair style's contact state to LIGGGHTS whenever LIGGGHTS needs it.

   pair_style gran model dust keeps each contact's history in its own arrays between neighbour-list
   builds (pair_gran_dust.cpp). LIGGGHTS's fix contacthistory carries the history across a build (and
   across MPI ranks) from the neighbour list's history arrays, which it reads in pre_exchange. This fix
   writes the pair style's state into those arrays (PairGranDust::store_history) and then has fix
   contacthistory take them over at once (its pre_exchange, as delete_atoms calls it); likewise
   before a run's setup; and at the end of every run it writes the state back, so that between runs
   LIGGGHTS's arrays hold the state as they always did. The pair style reloads its arrays after each
   neighbour-list build. */

#ifndef FIX_DUST_HISTORY_H
#define FIX_DUST_HISTORY_H

#include "fix.h"

namespace LAMMPS_NS {

class FixDustHistory : public Fix {
 public:
  FixDustHistory(class LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {}
  static Fix *creator(class LAMMPS *lmp, int narg, char **arg) { return new FixDustHistory(lmp, narg, arg); }

  int setmask() override;
  void setup_pre_exchange() override { store(true); }
  void pre_exchange() override { store(true); }
  void min_setup_pre_exchange() override { store(true); }
  void min_pre_exchange() override { store(true); }
  void post_run() override { store(false); }

 private:
  void store(bool hand_over);
};

}  // namespace LAMMPS_NS

#endif
