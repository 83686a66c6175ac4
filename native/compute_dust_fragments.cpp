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

namespace {
const int FIELDS = 11;  // per gathered grain: x (3), v (3), omega (3), radius, mass
const int ENERGY_COLUMNS = dust::N_CHANNELS;  // of fix dust_energy

// The least, over t >= 0, of |a + b t| - s t: how close two centres a apart, b their relative velocity,
// come while their bounding spheres grow by s t in all (-inf when they grow faster than they part).
// |a + b t| - s t is convex in t; its minimum lies at t = max(0, t*), t* the root of its derivative,
// t* = (-a.b + s sqrt((|b|^2 |a|^2 - (a.b)^2) / (|b|^2 - s^2))) / |b|^2  (analysis.departure.closest_gap).
double closest_gap(const double *a, const double *b, double s) {
  const double aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
  const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const double bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  if (bb <= s * s) return bb == 0.0 && s == 0.0 ? std::sqrt(aa) : -HUGE_VAL;
  const double t = std::max(0.0, (-ab + s * std::sqrt(std::max(0.0, bb * aa - ab * ab) / (bb - s * s))) / bb);
  return std::sqrt(std::max(0.0, aa + 2.0 * ab * t + bb * t * t)) - s * t;
}

double parse_number(Error *error, const char *text, const char *what) {
  char *end = nullptr;
  const double value = strtod(text, &end);
  if (end == text || *end != '\0' || !(value >= 0.0))
    error->all(FLERR, what);
  return value;
}

}  // namespace

ComputeDustFragments::ComputeDustFragments(LAMMPS *lmp, int &iarg, int narg, char **arg)
    : Compute(lmp, iarg, narg, arg), cutoff_(-1.0), departures_every_(0), departure_energy_(0.0), nmax_(0),
      last_departure_step_(-1), n_left_(0), pending_grains_(0), natoms_at_flag_(-1) {
  while (iarg < narg) {
    if (strcmp(arg[iarg], "cutoff") == 0 && iarg + 1 < narg) {
      cutoff_ = parse_number(error, arg[iarg + 1], "compute dust/fragments: 'cutoff' needs a positive number [m]");
      iarg += 2;
    } else if (strcmp(arg[iarg], "departures_every") == 0 && iarg + 1 < narg) {
      char *end = nullptr;
      departures_every_ = strtol(arg[iarg + 1], &end, 10);
      if (end == arg[iarg + 1] || *end != '\0' || departures_every_ < 0)
        error->all(FLERR, "compute dust/fragments: 'departures_every' needs a whole number of steps >= 0");
      iarg += 2;
    } else if (strcmp(arg[iarg], "departure_energy") == 0 && iarg + 1 < narg) {
      departure_energy_ = parse_number(error, arg[iarg + 1],
                                       "compute dust/fragments: 'departure_energy' needs a number >= 0 [J]");
      iarg += 2;
    } else {
      error->all(FLERR, "compute dust/fragments: expected 'cutoff D', 'departures_every N' or "
                        "'departure_energy E', got an unknown keyword");
    }
  }
  if (!(cutoff_ > 0.0)) error->all(FLERR, "compute dust/fragments: 'cutoff D' is required (D > 0)");
  vector_flag = 1;
  size_vector = N_VALUES;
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

void ComputeDustFragments::compute_vector() {
  invoked_vector = invoked_peratom = update->ntimestep;
  const int nlocal = atom->nlocal;
  commit_pending();
  gather();
  const int64_t count = find_fragments();
  measure_fragments(count);

  // the largest two present fragments (those that may not leave), then the largest two of all
  int64_t first = -1, second = -1;
  for (int64_t f = 0; f < count; ++f) {
    if (first < 0 || fragments_[f].size > fragments_[first].size) { second = first; first = f; }
    else if (second < 0 || fragments_[f].size > fragments_[second].size) second = f;
  }
  std::vector<const Fragment *> candidates;
  if (first >= 0) candidates.push_back(&fragments_[first]);
  if (second >= 0) candidates.push_back(&fragments_[second]);
  for (const Fragment &gone : left_) if (gone.size > 0) candidates.push_back(&gone);
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Fragment *a, const Fragment *b) { return a->size > b->size; });
  values_[0] = static_cast<double>(count + n_left_);
  for (int k = 0; k < 2; ++k) {
    const bool there = static_cast<int>(candidates.size()) > k;
    values_[1 + k] = there ? static_cast<double>(candidates[k]->size) : 0.0;
    values_[3 + k] = there ? candidates[k]->internal : 0.0;
  }

  // departures, once per departure step (thermo shows the step again when the next chunk starts)
  departing_.assign(static_cast<size_t>(count), 0);
  for (int k = 5; k < N_VALUES; ++k) values_[k] = 0.0;
  const bigint step = update->ntimestep;
  if (departures_every_ > 0 && step % departures_every_ == 0 && step != last_departure_step_) {
    last_departure_step_ = step;
    find_departures(first, second);
  }
  if (atom->nmax > nmax_) {
    memory->destroy(vector_atom);
    nmax_ = atom->nmax;
    memory->create(vector_atom, nmax_, "dust/fragments:departed");
  }
  const int64_t my_first = offsets_[comm->me] / FIELDS;
  for (int i = 0; i < nlocal; ++i) vector_atom[i] = departing_[labels_[my_first + i]] ? 1.0 : 0.0;
  bank_departed_channels(nlocal);
}

void ComputeDustFragments::gather() {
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
}

int64_t ComputeDustFragments::find_fragments() {
  const int64_t n = static_cast<int64_t>(all_x_.size() / 3);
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
  return n > 0 ? dust_components(n, found, pairs_.data(), labels_.data()) : 0;
}

void ComputeDustFragments::measure_fragments(int64_t count) {
  const int64_t n = static_cast<int64_t>(labels_.size());
  fragments_.assign(static_cast<size_t>(count), Fragment());
  // centre of mass and its velocity
  for (int64_t i = 0; i < n; ++i) {
    const double *row = &all_[FIELDS * i];
    Fragment &f = fragments_[labels_[i]];
    ++f.size;
    f.mass += row[10];
    for (int k = 0; k < 3; ++k) {
      f.centre[k] += row[10] * row[k];
      f.velocity[k] += row[10] * row[3 + k];
    }
  }
  for (Fragment &f : fragments_)
    for (int k = 0; k < 3; ++k) {
      f.centre[k] /= f.mass;
      f.velocity[k] /= f.mass;
    }
  // about the centre: bounding radius, kinetic energy, angular momentum L and inertia
  // tensor J (solid spheres: I = 2/5 m r^2 each, J = sum m (|d|^2 1 - d d^T) + I 1)
  std::vector<double> kinetic(count, 0.0), L(3 * count, 0.0), J(9 * count, 0.0);
  for (int64_t i = 0; i < n; ++i) {
    const double *row = &all_[FIELDS * i];
    const int64_t label = labels_[i];
    Fragment &f = fragments_[label];
    const double m = row[10], inertia = 0.4 * m * row[9] * row[9];
    double d[3], u[3];
    for (int k = 0; k < 3; ++k) {
      d[k] = row[k] - f.centre[k];
      u[k] = row[3 + k] - f.velocity[k];
    }
    const double *w = &row[6];
    const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    f.reach = std::max(f.reach, std::sqrt(d2) + row[9]);
    kinetic[label] += 0.5 * m * u2 + 0.5 * inertia * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    double *l = &L[3 * label], *j = &J[9 * label];
    l[0] += m * (d[1] * u[2] - d[2] * u[1]) + inertia * w[0];
    l[1] += m * (d[2] * u[0] - d[0] * u[2]) + inertia * w[1];
    l[2] += m * (d[0] * u[1] - d[1] * u[0]) + inertia * w[2];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) j[3 * a + b] += (a == b ? m * d2 + inertia : 0.0) - m * d[a] * d[b];
  }
  // the rigid rotation Omega = J^-1 L, and the internal energy: kinetic less L . Omega / 2 (Cramer's
  // rule; J is symmetric positive definite: every grain adds I 1)
  auto det3 = [](const double *M) {
    return M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) + M[2] * (M[3] * M[7] - M[4] * M[6]);
  };
  for (int64_t label = 0; label < count; ++label) {
    const double *l = &L[3 * label], *j = &J[9 * label];
    const double det = det3(j);
    Fragment &f = fragments_[label];
    for (int c = 0; c < 3; ++c) {
      double M[9];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) M[3 * a + b] = b == c ? l[a] : j[3 * a + b];
      f.turn[c] = det3(M) / det;
    }
    const double rigid = 0.5 * (l[0] * f.turn[0] + l[1] * f.turn[1] + l[2] * f.turn[2]);
    // (a grain on its own has none, round-off aside)
    f.internal = f.size > 1 && kinetic[label] > rigid ? kinetic[label] - rigid : 0.0;
  }
  // spread speed: the largest speed of a grain relative to the fragment's rigid motion (a rigid turn
  // moves no grain away from the centre, so this bounds how fast any grain does)
  for (int64_t i = 0; i < n; ++i) {
    const double *row = &all_[FIELDS * i];
    Fragment &f = fragments_[labels_[i]];
    double d[3], u[3];
    for (int k = 0; k < 3; ++k) d[k] = row[k] - f.centre[k];
    const double *w = f.turn;
    u[0] = row[3] - f.velocity[0] - (w[1] * d[2] - w[2] * d[1]);
    u[1] = row[4] - f.velocity[1] - (w[2] * d[0] - w[0] * d[2]);
    u[2] = row[5] - f.velocity[2] - (w[0] * d[1] - w[1] * d[0]);
    f.spread = std::max(f.spread, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
  }
}

void ComputeDustFragments::find_departures(int64_t first, int64_t second) {
  const int64_t count = static_cast<int64_t>(fragments_.size());
  const int64_t size_limit = second >= 0 ? fragments_[second].size : 0;  // smaller than the second largest
  for (int64_t f = 0; f < count; ++f) {
    const Fragment &mine = fragments_[f];
    if (mine.size >= size_limit || mine.internal > departure_energy_) continue;
    bool gone = true;
    for (int64_t g = 0; g < count && gone; ++g) {
      if (g == f) continue;
      const Fragment &other = fragments_[g];
      double a[3], b[3];
      for (int k = 0; k < 3; ++k) {
        a[k] = mine.centre[k] - other.centre[k];
        b[k] = mine.velocity[k] - other.velocity[k];
      }
      gone = closest_gap(a, b, mine.spread + other.spread) > mine.reach + other.reach + cutoff_;
    }
    departing_[f] = gone ? 1 : 0;
  }
  // what they take with them: grains and kinetic energy; they count as left once the deck has deleted them
  const int64_t n = static_cast<int64_t>(labels_.size());
  double grains = 0.0, energy = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    if (!departing_[labels_[i]]) continue;
    const double *row = &all_[FIELDS * i];
    const double *v = &row[3], *w = &row[6];
    grains += 1.0;
    energy += 0.5 * row[10] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
              0.5 * 0.4 * row[10] * row[9] * row[9] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  }
  values_[5] = grains;
  values_[6] = energy;
  pending_.clear();
  for (int64_t f = 0; f < count; ++f)
    if (departing_[f]) pending_.push_back(fragments_[f]);
  pending_grains_ = static_cast<bigint>(grains);
  natoms_at_flag_ = atom->natoms;
}

void ComputeDustFragments::commit_pending() {
  // the fragments flagged last time have left if the deck deleted exactly their grains since
  if (!pending_.empty() && atom->natoms == natoms_at_flag_ - pending_grains_) {
    for (const Fragment &gone : pending_) {
      ++n_left_;
      left_.push_back(gone);
      std::stable_sort(left_.begin(), left_.end(), [](const Fragment &a, const Fragment &b) { return a.size > b.size; });
      if (left_.size() > 2) left_.resize(2);
    }
  }
  pending_.clear();
  pending_grains_ = 0;
}

void ComputeDustFragments::bank_departed_channels(int nlocal) {
  double mine[ENERGY_COLUMNS] = {};
  Fix *energy_fix = modify->find_fix_id("dust_energy");
  if (energy_fix && energy_fix->peratom_flag && energy_fix->size_peratom_cols == ENERGY_COLUMNS) {
    double **energy = energy_fix->array_atom;
    for (int i = 0; i < nlocal; ++i)
      if (vector_atom[i] != 0.0)
        for (int k = 0; k < ENERGY_COLUMNS; ++k) mine[k] += energy[i][k];
  }
  MPI_Allreduce(mine, &values_[DEPARTED_CHANNELS], ENERGY_COLUMNS, MPI_DOUBLE, MPI_SUM, world);
}
