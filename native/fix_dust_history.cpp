/* fix dust/history: see fix_dust_history.h. */

#include "fix_dust_history.h"

#include "fix_contact_history.h"
#include "force.h"
#include "pair_gran_dust.h"

using namespace LAMMPS_NS;
using namespace FixConst;

int FixDustHistory::setmask()
{
  return PRE_EXCHANGE | MIN_PRE_EXCHANGE;
}

/* The pair style's state into LIGGGHTS's neighbour-list history; before an exchange (hand_over), fix
   contacthistory then copies that history into its per-atom arrays at once, as delete_atoms has it do,
   whatever its place among the fixes. */
void FixDustHistory::store(bool hand_over)
{
  PairGranDust *pair = dynamic_cast<PairGranDust *>(force->pair);
  if (!pair || !pair->store_history() || !hand_over) return;
  if (FixContactHistory *contact_history = pair->get_fix_history()) contact_history->pre_exchange();
}
