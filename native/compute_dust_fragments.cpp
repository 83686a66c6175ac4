/* compute dust/fragments: see compute_dust_fragments.h. */

#include "compute_dust_fragments.h"

#include <mpi.h>

#include <cstdlib>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "contact_graph.h"
#include "error.h"
#include "update.h"

using namespace LAMMPS_NS;

ComputeDustFragments::ComputeDustFragments(LAMMPS *lmp, int &iarg, int narg, char **arg)
    : Compute(lmp, iarg, narg, arg), cutoff_(-1.0) {
  while (iarg < narg) {
    if (strcmp(arg[iarg], "cutoff") == 0 && iarg + 1 < narg) {
      char *end = nullptr;
      cutoff_ = strtod(arg[iarg + 1], &end);
      if (end == arg[iarg + 1] || *end != '\0' || !(cutoff_ > 0.0))
        error->all(FLERR, "compute dust/fragments: 'cutoff' needs a positive number [m]");
      iarg += 2;
    } else {
      error->all(FLERR, "compute dust/fragments: expected 'cutoff D', got an unknown keyword");
    }
  }
  if (!(cutoff_ > 0.0)) error->all(FLERR, "compute dust/fragments: 'cutoff D' is required");
  vector_flag = 1;
  size_vector = 3;
  extvector = 0;
  vector = values_;
  values_[0] = values_[1] = values_[2] = 0.0;
}

ComputeDustFragments::~ComputeDustFragments() {}

void ComputeDustFragments::compute_vector() {
  invoked_vector = update->ntimestep;
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  local_x_.resize(3 * static_cast<size_t>(nlocal));
  for (int i = 0; i < nlocal; ++i)
    for (int k = 0; k < 3; ++k) local_x_[3 * i + k] = x[i][k];

  // every rank gathers every position (the fragments of a few thousand grains are cheap to find)
  const int nprocs = comm->nprocs;
  counts_.assign(nprocs, 0);
  offsets_.assign(nprocs, 0);
  const int mine = 3 * nlocal;
  MPI_Allgather(&mine, 1, MPI_INT, counts_.data(), 1, MPI_INT, world);
  int total = 0;
  for (int p = 0; p < nprocs; ++p) { offsets_[p] = total; total += counts_[p]; }
  all_x_.resize(static_cast<size_t>(total));
  MPI_Allgatherv(local_x_.data(), mine, MPI_DOUBLE, all_x_.data(), counts_.data(), offsets_.data(), MPI_DOUBLE,
                 world);
  const int64_t n = total / 3;

  int64_t found = dust_contact_pairs(n, all_x_.data(), cutoff_, 0, nullptr);
  if (found < 0) error->all(FLERR, "compute dust/fragments: a coordinate is not finite, or the grains span "
                                   "more than 2^21 cut-offs");
  pairs_.resize(2 * static_cast<size_t>(found));
  dust_contact_pairs(n, all_x_.data(), cutoff_, found, pairs_.data());
  labels_.resize(static_cast<size_t>(n));
  const int64_t n_fragments = n > 0 ? dust_components(n, found, pairs_.data(), labels_.data()) : 0;

  sizes_.assign(static_cast<size_t>(n_fragments), 0);
  for (int64_t i = 0; i < n; ++i) ++sizes_[labels_[i]];
  int64_t n1 = 0, n2 = 0;
  for (int64_t s : sizes_) {
    if (s > n1) { n2 = n1; n1 = s; }
    else if (s > n2) n2 = s;
  }
  values_[0] = static_cast<double>(n_fragments);
  values_[1] = static_cast<double>(n1);
  values_[2] = static_cast<double>(n2);
}
