/* liggghts-dust: the stock LIGGGHTS driver plus pair_style gran model dust.

   Same command line as `liggghts` (-in, -log, -echo, -screen, ..., MPI-capable). Before the
   deck is read, the dust pair style is registered under the name "gran" in Force::pair_map
   (this LIGGGHTS's fix contacthistory looks its pair style up by that exact name), so in
   this binary `pair_style gran` means `pair_style gran model dust ...`; and compute
   dust/fragments (the fragment count and the two largest fragments), fix dust/history (which the
   pair style creates itself) and fix nve/sphere/dust (nve/sphere, vectorised) are registered.
   `liggghts-dust --dust-version` prints the engine version string and exits; `liggghts-dust
   --dust-channels` prints the columns of fix dust_energy, in order, as a JSON list (dust_channels.h);
   `liggghts-dust --dust-keywords` prints the pair style's table of sub-models and their deck keywords
   as JSON (SUB_MODELS in pair_gran_dust.cpp). */

#include <mpi.h>

#include <cstdio>
#include <cstring>

#include "force.h"
#include "compute_dust_fragments.h"
#include "dust_channels.h"
#include "fix_dust_history.h"
#include "fix_dust_nve_sphere.h"
#include "input.h"
#include "lammps.h"
#include "modify.h"
#include "pair_gran_dust.h"
#include "version.h"

#ifndef DUST_VERSION
#define DUST_VERSION "unknown"
#endif

namespace LAMMPS_NS {
// This LIGGGHTS keeps Modify's tables of compute and fix styles private and has no public way to add
// one; Modify befriends class Info (the `info` command). The driver's own Info holds only these
// registrations and is never used as the library's Info (it shares no member with it).
class Info {
 public:
  static void register_dust_styles(Modify *modify) {
    (*modify->compute_map)["dust/fragments"] = &ComputeDustFragments::creator;
    (*modify->fix_map)["dust/history"] = &FixDustHistory::creator;
    (*modify->fix_map)["nve/sphere/dust"] = &FixDustNVESphere::creator;
  }
};
}  // namespace LAMMPS_NS

using namespace LAMMPS_NS;

int main(int argc, char **argv)
{
  if (argc == 2 && strcmp(argv[1], "--dust-version") == 0) {
    printf("liggghts-dust %s (LAMMPS core %s)\n", DUST_VERSION, LAMMPS_VERSION);
    return 0;
  }
  if (argc == 2 && strcmp(argv[1], "--dust-channels") == 0) {
    for (int k = 0; k < dust::N_CHANNELS; k++) printf("%s\"%s\"", k == 0 ? "[" : ", ", dust::channel_name(k));
    printf("]\n");
    return 0;
  }
  if (argc == 2 && strcmp(argv[1], "--dust-keywords") == 0) {
    PairGranDust::print_keywords(stdout);
    return 0;
  }
  MPI_Init(&argc, &argv);
  LAMMPS *lmp = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  (*lmp->force->pair_map)["gran"] = &PairGranDust::creator;
  Info::register_dust_styles(lmp->modify);
  lmp->input->file();
  delete lmp;
  MPI_Finalize();
  return 0;
}
