// Contact graph of one frame for dustcampaign.engine.contact_graph (loaded with ctypes; no Python headers).
// Pairs closer than a cut-off come from a cell list whose occupied cells live in a hash table, so
// a frame whose fragments have flown far apart costs no more than a compact one; fragments are
// the connected components of those pairs, by union-find (Stoddard 1978's clusters).

#include <cmath>
#include <cstdint>
#include <vector>

namespace {

// Cell coordinates are packed as 21 bits each into one 64-bit key. Packing is linear, so the key
// of a neighbour is the cell's key plus the packed (possibly negative) offset.
const int64_t CELL_BITS = 21;
const int64_t CELL_LIMIT = int64_t(1) << CELL_BITS;

inline int64_t pack(int64_t ix, int64_t iy, int64_t iz) {
    return ix * CELL_LIMIT * CELL_LIMIT + iy * CELL_LIMIT + iz;
}

// Open-addressing hash table: occupied cell key -> dense cell index.
struct CellTable {
    std::vector<int64_t> keys;
    std::vector<int64_t> cells;
    uint64_t mask;
    int shift;  // 64 - log2(table size): the slot is the top bits of a Fibonacci hash

    explicit CellTable(int64_t n_points) {
        uint64_t size = 16;
        shift = 60;
        while (size < uint64_t(2 * n_points)) { size <<= 1; --shift; }
        keys.assign(size, -1);
        cells.assign(size, -1);
        mask = size - 1;
    }
    uint64_t slot_of(int64_t key) const { return (uint64_t(key) * 0x9E3779B97F4A7C15ULL) >> shift; }

    // The cell index of `key`, inserting it as `next` if it is new.
    int64_t insert(int64_t key, int64_t next) {
        uint64_t s = slot_of(key);
        while (keys[s] != -1 && keys[s] != key) s = (s + 1) & mask;
        if (keys[s] == -1) { keys[s] = key; cells[s] = next; }
        return cells[s];
    }
    int64_t find(int64_t key) const {
        uint64_t s = slot_of(key);
        while (keys[s] != -1) {
            if (keys[s] == key) return cells[s];
            s = (s + 1) & mask;
        }
        return -1;
    }
};

// The pairs closer than cutoff among points sorted into cells: cell c holds order[start[c] ..
// start[c + 1]); neighbour(c, k) is the index of its k-th forward neighbour cell, or -1 if that
// cell is empty and has no index. Returns how many pairs were found.
template <class Neighbour>
int64_t pairs_in_cells(const std::vector<int64_t>& start, const std::vector<int64_t>& order, Neighbour neighbour,
                       const double* x, double cutoff, int64_t capacity, int64_t* pairs) {
    const double cut2 = cutoff * cutoff;
    int64_t found = 0;
    auto test = [&](int64_t i, int64_t j) {
        const double dx = x[3 * i] - x[3 * j], dy = x[3 * i + 1] - x[3 * j + 1], dz = x[3 * i + 2] - x[3 * j + 2];
        if (dx * dx + dy * dy + dz * dz < cut2) {
            if (found < capacity) {
                pairs[2 * found] = i < j ? i : j;
                pairs[2 * found + 1] = i < j ? j : i;
            }
            ++found;
        }
    };
    const int64_t n_cells = int64_t(start.size()) - 1;
    for (int64_t c = 0; c < n_cells; ++c) {
        const int64_t a0 = start[c], a1 = start[c + 1];
        if (a0 == a1) continue;
        for (int64_t a = a0; a < a1; ++a)
            for (int64_t b = a + 1; b < a1; ++b) test(order[a], order[b]);
        for (int k = 0; k < 13; ++k) {
            const int64_t nc = neighbour(c, k);
            if (nc < 0) continue;
            for (int64_t a = a0; a < a1; ++a)
                for (int64_t b = start[nc]; b < start[nc + 1]; ++b) test(order[a], order[b]);
        }
    }
    return found;
}

// Counting sort of the points by cell: returns start (size n_cells + 1) and fills order.
std::vector<int64_t> sort_by_cell(const std::vector<int64_t>& cell_of, int64_t n_cells, std::vector<int64_t>& order) {
    std::vector<int64_t> start(n_cells + 1, 0);
    for (int64_t c : cell_of) ++start[c + 1];
    for (int64_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
    std::vector<int64_t> fill(start.begin(), start.end() - 1);
    order.resize(cell_of.size());
    for (size_t i = 0; i < cell_of.size(); ++i) order[fill[cell_of[i]]++] = int64_t(i);
    return start;
}

int64_t find_root(std::vector<int64_t>& parent, int64_t i) {
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];  // path halving
        i = parent[i];
    }
    return i;
}

}  // namespace

extern "C" {

// All pairs (i, j), i < j, of the n points x (row-major, n x 3) with |x_i - x_j| < cutoff, written
// to pairs (2 entries per pair) up to `capacity` pairs. Returns the number of pairs found (when it
// exceeds capacity, only the first `capacity` were written: call again with a larger buffer), or -1
// when a coordinate is not finite or the frame spans more than 2^21 cut-offs in some direction
// (the caller must use another method).
int64_t dust_contact_pairs(int64_t n, const double* x, double cutoff, int64_t capacity, int64_t* pairs) {
    if (n < 2) return 0;
    double lo[3] = {x[0], x[1], x[2]};
    double hi[3] = {x[0], x[1], x[2]};
    for (int64_t i = 0; i < 3 * n; ++i) {
        const double v = x[i];
        if (!std::isfinite(v)) return -1;
        const int d = int(i % 3);
        lo[d] = v < lo[d] ? v : lo[d];
        hi[d] = v > hi[d] ? v : hi[d];
    }
    // cell coordinates start at 1: a layer of empty cells around the frame means no neighbour of
    // an occupied cell is ever outside the grid
    const double inv = 1.0 / cutoff;
    int64_t extent[3];
    for (int d = 0; d < 3; ++d) {
        if (!((hi[d] - lo[d]) * inv < double(CELL_LIMIT - 4))) return -1;
        extent[d] = int64_t((hi[d] - lo[d]) * inv) + 3;
    }
    std::vector<int64_t> grid(3 * n);
    for (int64_t i = 0; i < 3 * n; ++i) grid[i] = 1 + int64_t((x[i] - lo[i % 3]) * inv);

    // each unordered pair of neighbouring cells once: the cell itself and 13 of its 26 neighbours
    static const int offsets[13][3] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0},  {-1, -1, 1},
                                       {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1},  {1, 0, 1},
                                       {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};
    std::vector<int64_t> cell_of(n), order;
    const double box_cells = double(extent[0]) * double(extent[1]) * double(extent[2]);
    if (box_cells <= 16.0 * double(n) + 4096.0) {
        // a compact frame: every cell of the box, indexed directly
        const int64_t ny = extent[1], nz = extent[2];
        int64_t step[13];
        for (int k = 0; k < 13; ++k) step[k] = (offsets[k][0] * ny + offsets[k][1]) * nz + offsets[k][2];
        for (int64_t i = 0; i < n; ++i) cell_of[i] = (grid[3 * i] * ny + grid[3 * i + 1]) * nz + grid[3 * i + 2];
        const std::vector<int64_t> start = sort_by_cell(cell_of, extent[0] * ny * nz, order);
        return pairs_in_cells(start, order, [&](int64_t c, int k) { return c + step[k]; }, x, cutoff, capacity, pairs);
    }
    // grains spread far apart: only the occupied cells, numbered in order of first appearance and
    // found through a hash table of their packed coordinates
    int64_t step[13];
    for (int k = 0; k < 13; ++k) step[k] = pack(offsets[k][0], offsets[k][1], offsets[k][2]);
    CellTable table(n);
    std::vector<int64_t> keys;
    for (int64_t i = 0; i < n; ++i) {
        const int64_t key = pack(grid[3 * i], grid[3 * i + 1], grid[3 * i + 2]);
        cell_of[i] = table.insert(key, int64_t(keys.size()));
        if (cell_of[i] == int64_t(keys.size())) keys.push_back(key);
    }
    const std::vector<int64_t> start = sort_by_cell(cell_of, int64_t(keys.size()), order);
    return pairs_in_cells(start, order, [&](int64_t c, int k) { return table.find(keys[c] + step[k]); }, x, cutoff,
                          capacity, pairs);
}

// Connected components of the graph on n vertices with m edges (pairs, 2 entries each). labels[i]
// becomes the component of vertex i, numbered 0, 1, ... in order of each component's smallest vertex.
// Returns the number of components.
int64_t dust_components(int64_t n, int64_t m, const int64_t* pairs, int64_t* labels) {
    std::vector<int64_t> parent(n);
    for (int64_t i = 0; i < n; ++i) parent[i] = i;
    for (int64_t e = 0; e < m; ++e) {
        const int64_t a = find_root(parent, pairs[2 * e]), b = find_root(parent, pairs[2 * e + 1]);
        if (a < b) parent[b] = a;  // the root is always the smallest vertex of its component
        else if (b < a) parent[a] = b;
    }
    int64_t n_components = 0;
    for (int64_t i = 0; i < n; ++i) {
        const int64_t root = find_root(parent, i);
        labels[i] = root == i ? n_components++ : labels[root];
    }
    return n_components;
}

}  // extern "C"
