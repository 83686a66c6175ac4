/* compute dust/fragments: see compute_dust_fragments.h. */

#include "compute_dust_fragments.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "atom.h"
#include "comm.h"
#include "contact_graph.h"
#include "error.h"
#include "fix.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

using namespace LAMMPS_NS;

ComputeDustFragments::ComputeDustFragments(LAMMPS *lmp, int &iarg, int narg, char **arg)
    : Compute(lmp, iarg, narg, arg), cutoff_(-1.0), departures_every_(0), nmax_(0) {
  while (iarg < narg) {
    if (strcmp(arg[iarg], "cutoff") == 0 && iarg + 1 < narg) {
      char *end = nullptr;
      cutoff_ = strtod(arg[iarg + 1], &end);
      if (end == arg[iarg + 1] || *end != '\0' || !(cutoff_ > 0.0))
        error->all(FLERR, "compute dust/fragments: 'cutoff' needs a positive number [m]");
      iarg += 2;
    } else if (strcmp(arg[iarg], "departures_every") == 0 && iarg + 1 < narg) {
      char *end = nullptr;
      departures_every_ = strtol(arg[iarg + 1], &end, 10);
      if (end == arg[iarg + 1] || *end != '\0' || departures_every_ < 0)
        error->all(FLERR, "compute dust/fragments: 'departures_every' needs a whole number of steps >= 0");
      iarg += 2;
    } else {
      error->all(FLERR, "compute dust/fragments: expected 'cutoff D' or 'departures_every N', got an unknown keyword");
    }
  }
  if (!(cutoff_ > 0.0)) error->all(FLERR, "compute dust/fragments: 'cutoff D' is required");
  vector_flag = 1;
  size_vector = 14;
  extvector = 0;
  vector = values_;
  for (double &value : values_) value = 0.0;
  peratom_flag = 1;
  size_peratom_cols = 0;
  vector_atom = nullptr;
}

ComputeDustFragments::~ComputeDustFragments() { memory->destroy(vector_atom); }

void ComputeDustFragments::compute_peratom() {
  if (invoked_vector != update->ntimestep) compute_vector();
}

namespace {
const int FIELDS = 11;  // x (3), v (3), omega (3), radius, mass
}

void ComputeDustFragments::compute_vector() {
  invoked_vector = update->ntimestep;
  const int nlocal = atom->nlocal;
  local_.resize(FIELDS * static_cast<size_t>(nlocal));
  for (int i = 0; i < nlocal; ++i) {
    double *row = &local_[FIELDS * static_cast<size_t>(i)];
    for (int k = 0; k < 3; ++k) {
      row[k] = atom->x[i][k];
      row[3 + k] = atom->v[i][k];
      row[6 + k] = atom->omega[i][k];
    }
    row[9] = atom->radius[i];
    row[10] = atom->rmass[i];
  }

  // every rank gathers every grain (the fragments of a few thousand grains are cheap to find)
  const int nprocs = comm->nprocs;
  counts_.assign(nprocs, 0);
  offsets_.assign(nprocs, 0);
  const int mine = FIELDS * nlocal;
  MPI_Allgather(&mine, 1, MPI_INT, counts_.data(), 1, MPI_INT, world);
  int total = 0;
  for (int p = 0; p < nprocs; ++p) { offsets_[p] = total; total += counts_[p]; }
  all_.resize(static_cast<size_t>(total));
  MPI_Allgatherv(local_.data(), mine, MPI_DOUBLE, all_.data(), counts_.data(), offsets_.data(), MPI_DOUBLE, world);
  const int64_t n = total / FIELDS;
  all_x_.resize(3 * static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) all_x_[3 * i + k] = all_[FIELDS * i + k];

  // the pair search once per call: into the buffer the last call needed, again only if it has grown
  if (pairs_.size() < 2 * static_cast<size_t>(n)) pairs_.resize(2 * static_cast<size_t>(n));
  int64_t capacity = static_cast<int64_t>(pairs_.size() / 2);
  int64_t found = dust_contact_pairs(n, all_x_.data(), cutoff_, capacity, pairs_.data());
  if (found > capacity) {
    pairs_.resize(2 * static_cast<size_t>(found));
    found = dust_contact_pairs(n, all_x_.data(), cutoff_, found, pairs_.data());
  }
  if (found < 0) error->all(FLERR, "compute dust/fragments: a coordinate is not finite, or the grains span "
                                   "more than 2^21 cut-offs");
  labels_.resize(static_cast<size_t>(n));
  const int64_t n_fragments = n > 0 ? dust_components(n, found, pairs_.data(), labels_.data()) : 0;

  // the two largest fragments (the first of equal sizes, in label order)
  sizes_.assign(static_cast<size_t>(n_fragments), 0);
  for (int64_t i = 0; i < n; ++i) ++sizes_[labels_[i]];
  int64_t first = -1, second = -1;
  for (int64_t f = 0; f < n_fragments; ++f) {
    if (first < 0 || sizes_[f] > sizes_[first]) { second = first; first = f; }
    else if (second < 0 || sizes_[f] > sizes_[second]) second = f;
  }
  values_[0] = static_cast<double>(n_fragments);
  values_[1] = first >= 0 ? static_cast<double>(sizes_[first]) : 0.0;
  values_[2] = second >= 0 ? static_cast<double>(sizes_[second]) : 0.0;
  values_[3] = first >= 0 ? internal_energy(first) : 0.0;
  values_[4] = second >= 0 ? internal_energy(second) : 0.0;

  // the departure flags of this rank's grains, current with the vector (none off the departure steps)
  if (departures_every_ > 0 && update->ntimestep % departures_every_ == 0) {
    find_departed(n_fragments);
  } else {
    departed_.assign(static_cast<size_t>(n), 0.0);
    values_[5] = values_[6] = 0.0;
  }
  if (atom->nmax > nmax_) {
    memory->destroy(vector_atom);
    nmax_ = atom->nmax;
    memory->create(vector_atom, nmax_, "dust/fragments:departed");
  }
  const int64_t my_first = offsets_[comm->me] / FIELDS;
  for (int i = 0; i < nlocal; ++i) vector_atom[i] = departed_[my_first + i];
  invoked_peratom = update->ntimestep;
  bank_departed_channels(nlocal);
}

void ComputeDustFragments::bank_departed_channels(int nlocal) {
  const int columns = 7;  // of fix dust_energy (pair_gran_dust.h)
  double mine[columns] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  Fix *energy_fix = modify->find_fix_id("dust_energy");
  if (energy_fix && energy_fix->peratom_flag && energy_fix->size_peratom_cols == columns) {
    double **energy = energy_fix->array_atom;
    for (int i = 0; i < nlocal; ++i)
      if (vector_atom[i] != 0.0)
        for (int k = 0; k < columns; ++k) mine[k] += energy[i][k];
  }
  MPI_Allreduce(mine, &values_[7], columns, MPI_DOUBLE, MPI_SUM, world);
}

void ComputeDustFragments::find_departed(int64_t n_fragments) {
  const int64_t n = static_cast<int64_t>(labels_.size());
  // per fragment: mass, centre of mass, its velocity, bounding radius and spread speed
  std::vector<double> mass(n_fragments, 0.0), centre(3 * n_fragments, 0.0), velocity(3 * n_fragments, 0.0);
  std::vector<double> reach(n_fragments, 0.0), spread(n_fragments, 0.0);
  for (int64_t i = 0; i < n; ++i) {
    const double *row = &all_[FIELDS * i];
    const int64_t f = labels_[i];
    mass[f] += row[10];
    for (int k = 0; k < 3; ++k) {
      centre[3 * f + k] += row[10] * row[k];
      velocity[3 * f + k] += row[10] * row[3 + k];
    }
  }
  for (int64_t f = 0; f < n_fragments; ++f)
    for (int k = 0; k < 3; ++k) {
      centre[3 * f + k] /= mass[f];
      velocity[3 * f + k] /= mass[f];
    }
  for (int64_t i = 0; i < n; ++i) {
    const double *row = &all_[FIELDS * i];
    const int64_t f = labels_[i];
    double d2 = 0.0, u2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double d = row[k] - centre[3 * f + k], u = row[3 + k] - velocity[3 * f + k];
      d2 += d * d;
      u2 += u * u;
    }
    reach[f] = std::max(reach[f], std::sqrt(d2) + row[9]);
    spread[f] = std::max(spread[f], std::sqrt(u2));
  }
  // a monomer has left for good when every other fragment is out of its reach and falling behind
  departed_.assign(static_cast<size_t>(n), 0.0);
  double count = 0.0, energy = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    const int64_t f = labels_[i];
    if (sizes_[f] != 1) continue;
    const double *row = &all_[FIELDS * i];
    bool gone = true;
    for (int64_t g = 0; g < n_fragments && gone; ++g) {
      if (g == f) continue;
      double a[3], b[3];
      for (int k = 0; k < 3; ++k) {
        a[k] = row[k] - centre[3 * g + k];
        b[k] = row[3 + k] - velocity[3 * g + k];
      }
      const double distance = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
      const double receding = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / distance;
      gone = distance > reach[g] + row[9] + cutoff_ && receding >= spread[g];
    }
    if (!gone) continue;
    departed_[i] = 1.0;
    const double *v = &row[3], *w = &row[6];
    count += 1.0;
    energy += 0.5 * row[10] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
              0.5 * 0.4 * row[10] * row[9] * row[9] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  }
  values_[5] = count;
  values_[6] = energy;
}

double ComputeDustFragments::internal_energy(int64_t label) const {
  const int64_t n = static_cast<int64_t>(labels_.size());
  // centre of mass and its velocity
  double mass = 0.0, centre[3] = {0.0, 0.0, 0.0}, velocity[3] = {0.0, 0.0, 0.0};
  for (int64_t i = 0; i < n; ++i) {
    if (labels_[i] != label) continue;
    const double *row = &all_[FIELDS * i];
    mass += row[10];
    for (int k = 0; k < 3; ++k) {
      centre[k] += row[10] * row[k];
      velocity[k] += row[10] * row[3 + k];
    }
  }
  for (int k = 0; k < 3; ++k) {
    centre[k] /= mass;
    velocity[k] /= mass;
  }
  // kinetic energy in the centre-of-mass frame, angular momentum L and inertia tensor J about the centre
  // (solid spheres: I = 2/5 m r^2 each, J = sum m (|d|^2 1 - d d^T) + I 1)
  double kinetic = 0.0, L[3] = {0.0, 0.0, 0.0}, J[3][3] = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  for (int64_t i = 0; i < n; ++i) {
    if (labels_[i] != label) continue;
    const double *row = &all_[FIELDS * i];
    const double m = row[10], inertia = 0.4 * m * row[9] * row[9];
    double d[3], u[3];
    for (int k = 0; k < 3; ++k) {
      d[k] = row[k] - centre[k];
      u[k] = row[3 + k] - velocity[k];
    }
    const double *w = &row[6];
    kinetic += 0.5 * m * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) + 0.5 * inertia * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    L[0] += m * (d[1] * u[2] - d[2] * u[1]) + inertia * w[0];
    L[1] += m * (d[2] * u[0] - d[0] * u[2]) + inertia * w[1];
    L[2] += m * (d[0] * u[1] - d[1] * u[0]) + inertia * w[2];
    const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) J[a][b] += (a == b ? m * d2 + inertia : 0.0) - m * d[a] * d[b];
  }
  // Omega = J^-1 L by Cramer's rule (J is symmetric positive definite: every grain adds I 1)
  const double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                     J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
  double omega[3];
  for (int c = 0; c < 3; ++c) {
    double M[3][3];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) M[a][b] = b == c ? L[a] : J[a][b];
    omega[c] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
  }
  const double rigid = 0.5 * (L[0] * omega[0] + L[1] * omega[1] + L[2] * omega[2]);
  return kinetic > rigid ? kinetic - rigid : 0.0;
}
