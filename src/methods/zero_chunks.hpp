#pragma once
// Zero chunks (issue 11: each pair gets the cheapest model exact for it,
// below the leaves too). A mixed leaf pair goes to P2P whole, yet on scene
// A about half of its patch pairs are exactly zero: the sources below a
// receiver's horizon, or turned away from it, across a terminator. Each
// target leaf's compiled P2P ranges are cut into chunks of kZeroChunk
// consecutive source rows, and a chunk that no row of the leaf faces is
// dropped from the ranges. "Faces" is pointKernel's and the moment term's
// condition, a > 0 and b > 0 (a = n_i . d, b = -n_j . d, d = x_j - x_i);
// a chunk is dropped only when every one of its pairs has a or b below
// -kZeroChunkMargin |d|_1, so that the float kernel, whatever its
// contraction of the dot products, gives exactly 0 for each dropped pair:
// the apply then differs from the unpruned one by the order of its float
// sums only.
//
// A leaf is what a P2P tile packs (methods/fmm_passes.hpp: a list is
// packed once per tile of kGatherTile = 256 rows, the whole of a leaf of
// mlfmm's default size), so the pruned ranges cost the pair loop nothing
// but shorter runs.
// Finer row groups would drop more (scene A at N = 2e5, chunks of 16
// sources: 16% of the P2P pairs for the whole leaf, 30% for groups of 16
// rows, 36% for groups of 4; 51% of the pairs are zero), but the pair
// loop's per-run cost (the reductions and the vector tail of each call)
// ate what a per-group skip saved in a trial build (README, "Zero chunks").

#include <span>
#include <vector>

#include "kernel/point_cloud.hpp"
#include "methods/fmm_passes.hpp"

namespace radfmm {

constexpr Index kZeroChunk = 16;
// In units of |d|_1 = |dx| + |dy| + |dz|. Float's a (and b) of one pair,
// computed twice with different contractions from the same float
// coordinates, differ by at most about 8 u |d|_1 (u = 6e-8: the rounded
// differences d, then the three products and two sums); 1e-5 is about
// twenty times that. Exactly zero pairs within the margin are kept, not lost.
constexpr double kZeroChunkMargin = 1e-5;

// What dropZeroChunks removed: chunks and the patch pairs in them (rows of
// the target times the chunk's sources).
struct ZeroChunkCounts {
  Index chunks = 0;
  Index pairs = 0;
};

// Cuts each range of compiled[node], for node in targets (in parallel), into
// chunks of kZeroChunk rows from the range's first row, and keeps the
// chunks some row of rows[node] faces, adjacent ones merged. Sources and
// targets are rows of the one cloud.
template <typename Real>
ZeroChunkCounts dropZeroChunks(const PointCloud<Real>& cloud, const NodeRows& rows,
                               std::span<const int> targets, std::vector<Ranges>& compiled);

}  // namespace radfmm
