/* The contact graph of a set of points: pairs closer than a cut-off, and connected components.
   Implemented in contact_graph.cpp, which is both libdustgraph.so (dustcampaign.engine.contact_graph loads it
   with ctypes) and part of liggghts-dust (compute dust/fragments). */

#ifndef DUST_CONTACT_GRAPH_H
#define DUST_CONTACT_GRAPH_H

#include <cstdint>

extern "C" {
// pairs (i, j), i < j, of the n points x (n x 3) with |x_i - x_j| < cutoff, up to `capacity` of them;
// returns how many there are, or -1 for a non-finite coordinate or a frame too wide for the cell grid
int64_t dust_contact_pairs(int64_t n, const double *x, double cutoff, int64_t capacity, int64_t *pairs);
// labels[i] = connected component of vertex i (numbered by smallest vertex); returns their number
int64_t dust_components(int64_t n, int64_t m, const int64_t *pairs, int64_t *labels);
}

#endif
