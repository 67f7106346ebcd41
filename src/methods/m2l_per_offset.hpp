#pragma once
// Issue 11, part 5 (mlfmm's default, --m2l per-offset): its M2L precomputed per relative
// offset, as PVFMM and exafmm-t do. The far entries are grouped by their
// scale-free key (methods/m2l_offsets.hpp); every key with at least
// `minEntries` entries gets one operator K of the key's unit pair (split
// by the planar sides' normals where planar nodes are given, below)
// (h_T = 1; methods/m2l_kernel.hpp), dense, or truncated by SVD where
// rankTolerance > 0 (the singular values above rankTolerance x the
// largest kept: K ~ (U S) V^T, by the randomised range finder of
// methods/m2l_low_rank.hpp, the keys spread over OpenMP's threads). Each
// entry's M2L is then h_T^-2 K M, applied in batches of a key's entries
// (their multipoles gathered into one block, one matrix product, the
// locals scattered back).
//
// Threads: the targets are cut into tasks of consecutive nodes holding about
// taskEntries covered entries each, a cut fixed at setup; a task's entries
// are batched per key (keys in order, entries in far's order within one).
// A task writes only its own targets' locals, one thread at a time, and its
// batches and their order do not depend on the thread count, nor do
// Eigen's products inside (single-threaded inside a parallel region): the
// sums are bit-identical for any number of threads.
//
// What it costs and saves is measured in bench/bench_m2l.cpp (per entry)
// and bench/bench_mlfmm.cpp (the whole apply, RADFMM_BENCH_M2L_EXPERIMENT);
// it pays only where keys repeat, which needs the shared cube
// (MlfmmOptions::sharedCube): with each class's own cube almost every
// entry has a key of its own.
//
// Planar nodes (methods/planar_nodes.hpp), when given: an entry whose target
// or source has one normal gets the operator contracted with it on that
// side (P rows or columns instead of 3P), keyed by its normals in the key's
// frame too; a planar group of fewer than minEntries entries joins its
// offset's tensor operator (so the covered entries are the tensor keys').
// Its source's multipole enters as n_S . M (P x 3) and its target's local
// gains n_T (x) l, of which L2P reads n_T . L = l: exact to the normals'
// tolerance (1e-9).

#include <Eigen/Core>

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "boxes/box_tree.hpp"
#include "boxes/interaction_lists.hpp"
#include "methods/chebyshev.hpp"
#include "methods/planar_nodes.hpp"

namespace radfmm {

template <typename Real>
class M2lPerOffset {
 public:
  // bySymmetry: keys up to the 48 signed axis permutations (the symmetric
  // key of m2l_offsets.hpp): each entry's multipoles are relabelled into
  // its key's frame before the product and its locals back after it.
  // planar: empty, or per node of tree (planarNodes of the cloud mlfmm's
  // passes read).
  M2lPerOffset(const BoxTree& tree, const InteractionList& far, const ChebyshevBasis& basis, int minEntries,
               double rankTolerance, bool bySymmetry, int taskEntries, const PlanarNodes& planar = {});

  // Per entry of far (far.source's order): 1 when an operator here covers
  // it (the caller evaluates the others on the fly).
  const std::vector<char>& covered() const { return covered_; }

  // locals += the covered entries' M2L (of a planar target, n_T (x) n_T . M2L:
  // all that L2P reads). Node n's multipole (local) is the
  // 9P values at multipoles + mSlot[n] 9P (locals + lSlot[n] 9P), as mlfmm
  // stores them. The tasks spread over OpenMP's threads.
  void apply(const Real* multipoles, const std::vector<int>& mSlot, Real* locals, const std::vector<int>& lSlot) const;

  Index operators() const { return static_cast<Index>(ops_.size()); }
  Index coveredEntries() const { return coveredEntries_; }
  // Covered entries with a planar target and source, with one planar side
  Index planarEntries() const { return planarEntries_; }
  Index halfPlanarEntries() const { return halfPlanarEntries_; }
  Index planarNodes() const { return planarNodes_; }
  // Covered entries with a planar side on a tensor operator (their planar
  // group too small for its own)
  Index mergedEntries() const { return mergedEntries_; }
  // Factorisations whose divide-and-conquer SVD missed its check (m2l_low_rank.cpp)
  Index jacobiFallbacks() const { return jacobiFallbacks_; }
  // Of the truncated operators (each dense one's rows: 3P, or P for a
  // planar target); with planar operators not comparable with a run without
  Index rankSum() const { return rankSum_; }
  std::size_t bytes() const;
  Index relabels() const { return static_cast<Index>(relabels_.size()); }
  Index tasks() const { return static_cast<Index>(taskBegin_.size()) - 1; }
  Index batches() const { return static_cast<Index>(batches_.size()); }
  Index sampleSum() const { return sampleSum_; }  // of the range finder's sketches (truncated operators)
  double largestResidual() const { return largestResidual_; }  // the range finders' |K - Q Q^T K|_F / s_0
  double setupSeconds() const { return setupSeconds_; }

 private:
  using Matrix = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;
  struct Entry {
    int target, source;
    Real scale;   // h_T^-2
    int relabel;  // into relabels_, -1 for none (the key's own frame)
  };
  struct Relabel {
    std::vector<int> from;   // 3P rows
    std::vector<Real> sign;  // +-1
    std::vector<int> point;  // P: from's points, for a planar node's P values
    // The inverses: back[from[r]] = r, backSign[from[r]] = sign[r],
    // pointBack[point[a]] = a (the scatter back as a gather)
    std::vector<int> back;
    std::vector<Real> backSign;
    std::vector<int> pointBack;
  };
  struct Operator {
    Matrix left;   // K (3P x 3P), or LowRank's left (3P x r); P rows for a planar target
    Matrix right;  // LowRank's right (r x 3P) when truncated; P columns for a planar source
    bool truncated = false;
    bool planarTarget = false, planarSource = false;
  };
  struct Batch {
    int op;
    Index begin, end;  // into entries_
  };

  int rows_;  // 3P
  Eigen::Index maxRank_ = 0;
  std::vector<Operator> ops_;  // one per key (offset and planar normals)
  std::vector<Entry> entries_;  // by task, then operator, then far's order
  std::vector<Batch> batches_;  // by task
  std::vector<Index> taskBegin_{0};  // task k: batches_[taskBegin_[k], taskBegin_[k + 1])
  std::vector<Relabel> relabels_;
  std::map<int, int> mapIndex_;  // AxisMap id -> relabels_
  std::vector<char> covered_;
  std::vector<std::array<Real, 3>> normal_;  // per node: its one normal (planar nodes), else zero
  // The nodes on a planar side of a covered entry (node order), and each
  // node's index among them (-1: none)
  std::vector<int> planarSources_, planarTargets_, sourceIndex_, targetIndex_;
  Index planarEntries_ = 0, halfPlanarEntries_ = 0, planarNodes_ = 0, mergedEntries_ = 0;
  Index coveredEntries_ = 0, rankSum_ = 0, sampleSum_ = 0, jacobiFallbacks_ = 0;
  double largestResidual_ = 0.0;
  double setupSeconds_ = 0.0;
};

// The metrics' counts of `op` (relabels, operators, covered entries and
// those with planar sides, mean rank, bytes, SVD fallbacks, setup
// seconds); zeros for none (null: the experiment off).
template <typename Real>
nlohmann::json toJson(const M2lPerOffset<Real>* op);

extern template class M2lPerOffset<float>;
extern template class M2lPerOffset<double>;
extern template nlohmann::json toJson(const M2lPerOffset<float>*);
extern template nlohmann::json toJson(const M2lPerOffset<double>*);

}  // namespace radfmm
