#pragma once
// Mirrored P2P (issue 11): one kernel evaluation for both directions of a
// leaf pair. The point kernel is symmetric in its two patches: swapping
// receiver and source negates d and swaps a = n_i.d with b = -n_j.d, so
// pointKernel returns the same float, bit for bit, for (i, j) and (j, i).
// Where mlfmm's P2P lists hold a pair of distinct leaves in both directions
// (T gathers S and S gathers T), one loop over the |T| x |S| block adds
//
//   y_i += g_ij w_j   (i in T: the row sums, as P2P's gather)
//   y_j += g_ij w_i   (j in S: the column sums, accumulated per lane)
//
// so the pair costs one evaluation of the kernel and three more
// multiply-adds, instead of two evaluations (scene A at N = 1e5: 70% of
// P2P's patch pairs are in such pairs; the rest stays in the gather).
//
// Deterministic whatever the threads: pairs are grouped by their owner
// (the leaf with the lower rows) into chunks of bounded column rows; per
// chunk, each owner's pairs run in one task in list order, adding their row
// sums to the owner's rows and writing their column sums to a chunk
// buffer, then each partner leaf adds its column sums from that buffer in
// pair order. Every row thus receives the same additions in the same order
// for 1 or many threads.

#include <utility>
#include <vector>

#include "boxes/box_tree.hpp"
#include "boxes/interaction_lists.hpp"
#include "core/types.hpp"
#include "kernel/p2p.hpp"

namespace radfmm {

// Column rows per chunk: its buffer holds three doubles a row (24 MB).
constexpr Index kMirrorChunkRows = Index(1) << 20;

// The least share of P2P's patch pairs in mirrored leaf pairs for the pass
// to run: below it the gather alone is faster, its source ranges being
// longer without the mirrored entries. Measured at N = 1e5 (point rule, 2
// threads, quiet machine, medians of 3): scene A, 70% mirrored, P2P 0.247
// s against the gather's 0.286 s; scene B, 11% mirrored, 0.086 s against
// 0.077 s.
constexpr double kMirroredMinShare = 0.5;

struct MirroredPairs {
  struct Pair {
    int owner, partner;  // leaves, owner's rows below partner's
    Index column;        // first row of its column sums in the chunk buffer
  };
  std::vector<Pair> pairs;  // by chunk, owner, then the owner's list order (partners by row)
  // An owner's partners as runs of adjacent rows, whose column sums are
  // adjacent in the buffer too: rows [first, last), columns from `column`
  struct Run {
    Index first, last, column;
  };
  struct Owner {
    int leaf;
    Index runBegin, runEnd;  // its runs
    Index column, columns;   // its columns in the chunk buffer
  };
  std::vector<Run> runs;
  std::vector<Owner> owners;
  // Chunk c: pairs [chunkPairs[c], chunkPairs[c + 1]), owners
  // [chunkOwners[c], chunkOwners[c + 1])
  std::vector<Index> chunkPairs{0}, chunkOwners{0};
  // Per chunk, the partners' column sums to add, in pair order: partner
  // groups [chunkPartners[c], chunkPartners[c + 1]) of partnerPairs
  // (ranges of partnerOrder, pair indices by partner, then pair)
  std::vector<Index> chunkPartners{0};
  std::vector<std::pair<Index, Index>> partnerPairs;
  std::vector<Index> partnerOrder;
  Index bufferRows = 0;  // the largest chunk's column rows

  Index patchPairs = 0;  // patch pairs (both directions) the mirrored pass sums
  std::size_t bytes() const;
};

// The leaf pairs of `direct` (per target leaf: source nodes sorted by their
// first patch row, as directList in methods/dual_tree.hpp makes them)
// present in both directions, each leaf of at most kSourceBlock patches;
// `remaining` gets every other entry (the gather's list). None (and
// remaining = direct) when they hold less than minShare of the list's patch
// pairs. chunkRows: the column rows a chunk may hold (tests make it small).
MirroredPairs mirroredPairs(const InteractionList& direct, const BoxTree& tree, InteractionList& remaining,
                            double minShare = kMirroredMinShare, Index chunkRows = kMirrorChunkRows);

// out.row(r) += both directions of every mirrored pair, r a patch row of
// `cloud` (tree row order). buffer: scratch, resized as needed.
template <typename Real>
void applyMirrored(const MirroredPairs& mirrored, const BoxTree& tree, const PointCloud<Real>& cloud,
                   const SourceWeights<Real>& w, RgbField& out, std::vector<double>& buffer);

extern template void applyMirrored(const MirroredPairs&, const BoxTree&, const PointCloud<float>&,
                                   const SourceWeights<float>&, RgbField&, std::vector<double>&);
extern template void applyMirrored(const MirroredPairs&, const BoxTree&, const PointCloud<double>&,
                                   const SourceWeights<double>&, RgbField&, std::vector<double>&);

}  // namespace radfmm
