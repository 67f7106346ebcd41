#pragma once
// The error criterion for mixed pairs (issue 11, part 4, second half;
// method.md, section 5, "judge that error in radiosity units"). A mixed node
// pair (T, S) has some patch pairs with a clamped cosine and some without;
// exact refinement sends all of them to P2P. Two cheaper models, each wrong
// only on one side of the clamps:
//
//   zero    drop the pair: wrong by the clamped kernel itself,
//           dZ_ij = F_ij = A_j max(0, a) max(0, b) / (pi r^4)
//   smooth  the unclamped kernel (10) through the far field (only for a
//           well-separated pair): wrong where a clamp holds F at 0,
//           dS_ij = A_j |a b| / (pi r^4) where a <= 0 or b <= 0
//
// (a = n_i.d, b = -n_j.d, d = c_j - c_i; the smooth model's interpolation
// error comes on top, as for every facing far pair.) With source moments
// (--far-rule moment: every pair's rule is the moment rule, the far field's
// too, unclamped) the kernel gains the moment term g_ij = 1/2 H : M_j of
// kernel/triangle_quadrature's momentCorrection, so dZ_ij = |F_ij| with the
// term where both cosines are positive, and dS_ij = A_j |a b / r^4 + g_ij| / pi
// where a clamp holds; the screen bounds |g_ij| by 14 |b| tr(M_j) / r^5
// (g = b / r^6 (a (12 d.M.d / r^2 - 2 tr M) - 4 n_i.M.d) with |a| <= r,
// 0 <= d.M.d <= tr(M) r^2 and |M d| <= tr(M) r, M positive semidefinite).
//
// The budget is per receiver i and in the units of y = F x: the admitted
// pairs' error sum_S sum_{j in S} d_ij x_j must stay below `tolerance`.
// With x_j <= w_j (a bound on each source's radiosity, radiosityBounds),
// this holds when sum_S sum_j d_ij w_j <= tolerance, which the budget
// enforces greedily: a pair is admitted if, for every receiver of T, what
// it already spent plus the pair's weighted error (or an upper bound of it)
// fits; then that is spent. Which pairs come first is the order's
// (methods/mixed_order.hpp): by default coarsest first (the traversal is
// breadth first), or by work saved per unit of error.
// For the x of an actual apply receiver i's error is at most spent_i times
// the largest |x_j| / w_j over the sources of its admitted pairs
// (realisedBound): reported per apply, it holds whatever the w were, and is
// within the tolerance when x <= w.
//
// Deciding a pair costs, in three tiers (most pairs stop at the first two):
//
//   screen  per receiver i of T, against S's boxes (boxes/admissibility.hpp)
//           and sum_j w_j A_j / pi: upper bounds of both models' errors from
//           the ranges of a and b and the least distance of c_i to S's box,
//           O(|T|). A model whose bound fits every receiver is admitted
//           spending the bound, with no exact sum.
//   sample  the receivers with the largest bounds (kScreenSamples per
//           model) summed exactly over S, O(|S|) each: one whose exact error
//           exceeds its remaining budget rejects the model for certain,
//           since the exact check would find the same receiver.
//   check   what neither decides: the exact sum over every patch pair,
//           O(|T| |S|), within a setup-wide cap on the patch pairs checked
//           (maxCheckedPairs); beyond it the pair is refined, which is exact.
//
// A pair too large for the check (more than maxCheckPairs patch pairs) is
// refined unscreened: its children are screened in turn. Once the cap
// cannot take a pair, its screen neither samples (a sample can only refuse a
// model whose bound already misses, and without the check the bound is all
// that admits) nor finishes when both models' bounds miss some receiver.

#include <array>
#include <cstddef>
#include <vector>

#include "boxes/admissibility.hpp"
#include "boxes/box_tree.hpp"
#include "scene/patches.hpp"

namespace radfmm {

// Node pairs of at most this many leaves' worth of patch pairs
// (kMixedCheckLeafPairs x leafSize^2) are screened and may get the exact
// check; larger mixed pairs are refined unchecked. 64 covers a wall's leaf
// pairs and the two levels above them.
constexpr double kMixedCheckLeafPairs = 64.0;

// The setup-wide cap on the patch pairs the exact check sums, per patch, in
// leaf sizes: kMixedCheckLeavesPerPatch x leafSize x N. 16 leaves per
// patch is a fifth or less of the direct pairs one apply sums on scenes A
// and B at 1e5 (186 and 75 leaves per patch), so the checks cost less than
// one apply's P2P. Measured at 1e5: B checks 4.9e7 pairs (was 3.9e8) under
// the cap and keeps its 4,820 direct pairs per patch; A meets the cap
// (1.0e8, was 5.5e9) and refines 2e5 node pairs it leaves undecided.
constexpr double kMixedCheckLeavesPerPatch = 16.0;

// Receivers per model whose exact error the sample tier sums: those with
// the largest screening bounds.
constexpr int kScreenSamples = 2;

// Patches in tree row order, kernel frame, double: what the exact check reads.
struct RowPatches {
  std::vector<double> x, y, z, nx, ny, nz;
  std::vector<double> areaOverPi;  // A_j / pi, kernel frame
  // The triangles' second moments, packed as secondMoment's, same frame:
  // empty for point sources (the moment terms above only with them)
  std::array<std::vector<double>, 6> moment;
};

// w_j: a bound on the radiosity source j will have, the largest channel of
// E_j + rho_j H, where H bounds the irradiance F R anywhere. H is taken from
// the scene's power balance: the area-weighted mean emission over
// (1 - the area-weighted mean reflectance), the mean irradiance of a closed
// room at equilibrium (scene B: 1.33, where its largest converged wall
// radiosity, 0.894, over the floor's rho 0.725 is 1.23; scene A, open: 6.6
// against 0.901 / 0.8 = 1.13; test_mixed_pairs.cpp checks R <= w on both). Without emission (R = 0 is the
// solution, any x may be applied), w_j = 1: the tolerance is then per unit
// radiosity. #N, in patch id order.
std::vector<double> radiosityBounds(const Patches& patches);
// The weights mlfmm's budget uses: `bound` for every patch when positive
// (MlfmmOptions::radiosityBound), else radiosityBounds. #N, patch id order.
std::vector<double> mixedPairWeights(const Patches& patches, double bound);

class MixedPairBudget {
 public:
  enum class Treatment { Refine, Zero, Smooth };

  struct Admitted {
    int target, source;
    Treatment treatment;
    double unitError;  // max_i sum_{j in S} d_ij (or its bound): the error per unit of max |x_j| over S
    bool onBound;      // admitted on the screening bound, not on the exact check
    double priority;   // the order's key when admitted (methods/mixed_order.hpp); 0 breadth first
  };

  // rows: #N patches in tree row order; weights: w of each row (#N);
  // boxes: the tree's node boxes, read until release(). maxCheckPairs: the
  // largest pair screened; maxCheckedPairs: the cap on the exact checks'
  // patch pairs over the whole traversal.
  MixedPairBudget(const BoxTree& tree, const NodeBoxes& boxes, RowPatches rows,
                  std::vector<double> weights, double tolerance, double maxCheckPairs,
                  double maxCheckedPairs);

  // Whether the pair (target, source) is small enough to be screened.
  bool checkable(int target, int source) const;

  // Per receiver row of the target, each model's weighted error (exact, or
  // an upper bound), and over the receivers the largest unweighted one.
  // The rows are the caller's storage (errorRows(target) doubles: zero's
  // rows, then smooth's): the traversal keeps one buffer per chunk of node
  // pairs, not two allocations per pair (a million screens at N = 1e5 on
  // scene A; malloc and free were a tenth of its setup's profile).
  struct Errors {
    const double* zero = nullptr;    // #rows of the target
    const double* smooth = nullptr;  // #rows of the target
    Index rows = 0;
    double zeroUnit = 0.0, smoothUnit = 0.0;
  };
  // The doubles one screen or check of a pair with this target writes.
  std::size_t errorRows(int target) const { return 2 * static_cast<std::size_t>(tree_.patchesIn(target)); }

  // The first two tiers for one mixed pair, against the budget spent so far.
  // Reads only (the budget is spent between screens, never during them):
  // safe to run for many pairs at once. smoothAllowed: the pair is separated
  // and a far pass is cheaper than P2P.
  struct Screen {
    Errors bound;                       // upper bounds
    bool zeroRejected = false, smoothRejected = false;  // by a sampled receiver
    // The bound misses some receiver's room at the budget the screen read,
    // so it misses it later too (the budget spent only grows): the reserve
    // and the admission skip its fits()
    bool zeroMisses = false, smoothMisses = false;
    // After the cap is spent (no exact check left for a pair this size) a
    // pair is admitted only on a bound that fits; once both bounds (zero's,
    // and smooth's when allowed) miss some receiver's room, the rest of the
    // screen cannot change that (the budget spent only grows), so it stops:
    // the rows are then incomplete and the pair is refined.
    bool decidedRefine = false;
    Index sampledPairs = 0;
  };
  // storage: errorRows(target) doubles, which the Screen's bounds point into.
  // pair: pairBounds(boxes, target, source), which the traversal has from
  // the pair's classification.
  Screen screen(int target, int source, bool smoothAllowed, double* storage, const PairBounds& pair) const;
  Screen screen(int target, int source, bool smoothAllowed, double* storage) const {
    return screen(target, source, smoothAllowed, storage, pairBounds(*boxes_, target, source));
  }

  // Whether the screen leaves the pair to the exact check; if so and the
  // cap allows its pairs, reserves them and returns true. In traversal
  // order (the cap is spent as by one thread).
  bool reserveCheck(int target, int source, const Screen& screen, bool smoothAllowed);

  // The exact check of one mixed pair, into storage (errorRows(target)
  // doubles). Reads only.
  Errors check(int target, int source, double* storage) const;

  // The admission, in the traversal's order: Zero when the dropped part
  // fits every receiver's remaining budget, else Smooth when `smoothAllowed`
  // and its clamped part fits, else Refine; each model judged by the exact
  // check when there is one (`exact`, else null), else by its screening
  // bound unless a sample rejected it. Spends what it admits.
  // `priority`: recorded with the admission (mixed_order.hpp).
  Treatment admit(int target, int source, const Screen& screen, const Errors* exact, bool smoothAllowed,
                  double priority = 0.0);

  // Spends `spend` on every row of `rows` (tree rows) before the
  // traversal, for a pair of shapes dropped whole (a bilinear grid with
  // itself, bilinear_self.hpp; spend: its bound times the largest w_j of
  // the shape, so that x <= w keeps the error within it). realisedBound
  // reads the rows as the receivers and sources of one admitted pair.
  void spendDropped(std::vector<Index> rows, double spend);

  const std::vector<Admitted>& admitted() const { return admitted_; }
  // W_S = sum_{j in S} w_j A_j / pi, until release()
  double sourceWeight(int source) const {
    const auto s = static_cast<size_t>(source);
    return weightPrefix_[static_cast<size_t>(tree_.patchEnd[s])] - weightPrefix_[static_cast<size_t>(tree_.patchBegin[s])];
  }
  double tolerance() const { return tolerance_; }
  // The largest budget spent by any receiver (<= tolerance), in y's units
  // with the bounds w.
  double largestSpent() const;
  // After the traversal: frees the rows (7 doubles per patch, 13 with
  // moments), keeping the
  // bounds and the per-row budget spent, which realisedBound reads.
  void release();

  // For the x of one apply (#N by 3, tree row order): the largest, over the
  // receivers, of spent_i x max |x_jc| / w_j over the sources j of the
  // pairs admitted for i (a target node holding i), in y's units.
  double realisedBound(const RgbField& xRows) const;

  // What the tiers did, for the metrics
  struct Counts {
    Index screenedNodePairs = 0, sampledPairs = 0;  // sampledPairs: patch pairs summed by the sample tier
    Index checkedNodePairs = 0, checkedPairs = 0;   // the exact checks
    Index cappedNodePairs = 0;   // left to the check, refused by the cap (refined)
    Index refinedAfterCapNodePairs = 0;  // screened after the cap was spent, both bounds missing: refined, unsampled
    Index boundAdmittedNodePairs = 0;  // admitted on a screening bound
  };
  const Counts& counts() const { return counts_; }
  Index checkedPairs() const { return counts_.checkedPairs; }
  double maxCheckedPairs() const { return maxCheckedPairs_; }

 private:
  // Whether every receiver of the target still has room for `err`
  bool fits(int target, const double* err) const;
  // Receiver row i against source rows [j0, j1): {zero weighted, smooth
  // weighted, zero unit, smooth unit}, the exact check's sums
  std::array<double, 4> receiverErrors(Index i, Index j0, Index j1) const;
  template <bool Moments>
  std::array<double, 4> receiverErrorsOf(Index i, Index j0, Index j1) const;

  const BoxTree& tree_;
  const NodeBoxes* boxes_;
  RowPatches rows_;
  std::vector<double> weights_;
  std::vector<double> weightPrefix_, areaPrefix_;  // over rows: sums of w_j A_j / pi and of A_j / pi
  double tolerance_, maxCheckPairs_, maxCheckedPairs_;
  std::vector<double> spent_;  // per row
  std::vector<double> traceMax_;  // per node: the largest tr(M_j) of its rows (empty: point sources)
  std::vector<Admitted> admitted_;
  std::vector<std::vector<Index>> droppedRows_;  // spendDropped's rows, one list per pair
  Counts counts_;
  double reservedPairs_ = 0.0;
  double largestSpent_ = -1.0;  // set by release()
};

}  // namespace radfmm
