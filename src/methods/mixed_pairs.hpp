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
// error comes on top, as for every facing far pair.) Both are computed
// exactly, pair by pair, once in setup, for node pairs of at most
// maxCheckPairs patch pairs: a cost of one P2P of the pair, which the pair
// would otherwise pay in every apply.
//
// The budget is per receiver i and in the units of y = F x: the admitted
// pairs' error sum_S sum_{j in S} d_ij x_j must stay below `tolerance`.
// With x_j <= w_j (a bound on each source's radiosity, radiosityBounds),
// this holds when sum_S sum_j d_ij w_j <= tolerance, which the budget
// enforces greedily: a pair is admitted if, for every receiver of T, what
// it already spent plus the pair's weighted error fits; then it is spent.
// Pairs come coarsest first (the traversal is breadth first), so budget goes
// first to the pairs that save the most work. For the x of an actual apply
// receiver i's error is at most spent_i times the largest |x_j| / w_j over
// the sources of its admitted pairs (realisedBound): reported per apply, it
// holds whatever the w were, and is within the tolerance when x <= w.

#include <vector>

#include "boxes/box_tree.hpp"
#include "scene/patches.hpp"

namespace radfmm {

// Node pairs of at most this many leaves' worth of patch pairs
// (kMixedCheckLeafPairs x leafSize^2) get the exact check; larger mixed
// pairs are refined unchecked. 64 covers a wall's leaf pairs and the two
// levels above them; the check's setup cost is then a few P2P applies of
// the mixed pairs at most.
constexpr double kMixedCheckLeafPairs = 64.0;

// Patches in tree row order, kernel frame, double: what the exact check reads.
struct RowPatches {
  std::vector<double> x, y, z, nx, ny, nz;
  std::vector<double> areaOverPi;  // A_j / pi, kernel frame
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

class MixedPairBudget {
 public:
  enum class Treatment { Refine, Zero, Smooth };

  struct Admitted {
    int target, source;
    Treatment treatment;
    double unitError;  // max_i sum_{j in S} d_ij: the error per unit of max |x_j| over S
  };

  // rows: #N patches in tree row order; weights: w of each row (#N).
  MixedPairBudget(const BoxTree& tree, RowPatches rows, std::vector<double> weights,
                  double tolerance, double maxCheckPairs);

  // Whether the pair (target, source) is worth the exact check.
  bool checkable(int target, int source) const;

  // The exact check of one mixed pair: per receiver of the target, the
  // weighted error of each model; over the receivers, the largest
  // unweighted one. Reads only: safe to run for many pairs at once.
  struct Check {
    std::vector<double> zero, smooth;  // per receiver row of the target, weighted by w
    double zeroUnit = 0.0, smoothUnit = 0.0;
    Index pairs = 0;
  };
  Check check(int target, int source) const;

  // The admission of a checked pair, in the traversal's order: Zero when
  // the dropped part fits every receiver's remaining budget, else Smooth
  // when `smoothAllowed` (the pair is separated and a far pass is cheaper
  // than P2P) and its clamped part fits, else Refine. Spends what it admits.
  Treatment admit(int target, int source, const Check& check, bool smoothAllowed);

  const std::vector<Admitted>& admitted() const { return admitted_; }
  double tolerance() const { return tolerance_; }
  // The largest budget spent by any receiver (<= tolerance), in y's units
  // with the bounds w.
  double largestSpent() const;
  // After the traversal: frees the rows (7 doubles per patch), keeping the
  // bounds and the per-row budget spent, which realisedBound reads.
  void release();

  // For the x of one apply (#N by 3, tree row order): the largest, over the
  // receivers, of spent_i x max |x_jc| / w_j over the sources j of the
  // pairs admitted for i (a target node holding i), in y's units.
  double realisedBound(const RgbField& xRows) const;
  Index checkedPairs() const { return checkedPairs_; }

 private:
  const BoxTree& tree_;
  RowPatches rows_;
  std::vector<double> weights_;
  double tolerance_, maxCheckPairs_;
  std::vector<double> spent_;  // per row
  std::vector<Admitted> admitted_;
  Index checkedPairs_ = 0;
  double largestSpent_ = -1.0;  // set by release()
};

}  // namespace radfmm
