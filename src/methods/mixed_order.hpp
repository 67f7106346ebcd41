#pragma once
// The order in which mixed node pairs get the budget (issue 11, part 4;
// methods/mixed_pairs.hpp). The budget per receiver is a knapsack: each
// admitted pair spends some of it and saves the work its exact refinement
// would have cost. Breadth first (coarsest first) hands it to the coarse
// pairs, which spend their loose screening bounds on work the refinement
// would mostly have sent to the far field or dropped as zero anyway; on
// scene A at N = 1e5 that leaves 6,460 mixed direct pairs per patch in the
// terminator bands. SavedWorkPerError hands it out greedily by
//
//   priority = work saved / error spent,
//
// per receiver of the target, with
//   work   what the exact refinement of the pair costs one apply: its P2P
//          pairs plus its far passes' costs (dual_tree.hpp's units), over
//          the whole subtree of node pairs it refines into; for the smooth
//          model less the pair's own far pass
//   error  a cheap estimate of the model's error, from the pair's cosine
//          bounds (PairBounds) and the distance g from the middle of T's
//          centre box to S's (a typical receiver's; the gap between the
//          boxes is 0 for all neighbours): W_S min(a+ b+ / g^4, 1 / g^2)
//          for zero, W_S min(max(a- |b|, |a| b-) / g^4, 1 / g^2) for
//          smooth, W_S = sum_j w_j A_j / pi. Only the order reads it; what
//          is admitted and spent is decided by the budget's own screen,
//          sample and exact check, as before. (The screens' own bounds as
//          the estimate, computed in the survey, moved A's direct pairs by
//          1% and tripled the survey's time.)
//
// Measured at N = 1e5 against breadth first (README, "Mixed pairs"): A
// keeps 5% fewer direct pairs (9% fewer mixed) with a 4.6 times smaller
// sampled error, B the same pairs; the survey and plan cost about a second
// of setup. Not the default.
//
// It runs in three steps (dual_tree.cpp): a survey (the exact refinement,
// every screenable mixed pair a candidate, each product's cost charged to
// its nearest candidate), the plan (candidates in descending priority, in
// chunks like the traversal's: screens and checks in parallel against the
// budget spent before the chunk, admissions serial; a candidate whose
// ancestor is admitted is skipped, one whose descendants are admitted may
// still be, absorbing them), then the traversal again, admitting the
// planned pairs it reaches (not those an admitted ancestor absorbed). The
// budget guarantee is unchanged: each admission fits every receiver's
// remaining budget at its turn (MixedPairBudget::admit); an absorbed
// pair's spending stays in the budget, counted twice, so the reported
// bound can only be looser.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <string>

#include "boxes/admissibility.hpp"
#include "boxes/box_tree.hpp"
#include "methods/mixed_pairs.hpp"

namespace radfmm {

enum class MixedOrder { BreadthFirst, SavedWorkPerError };

// The CLI's names (`--mixed-order`): breadth-first, saved-work.
const char* mixedOrderName(MixedOrder order);
// From a name above; InputError naming the option otherwise.
MixedOrder parseMixedOrder(const std::string& name);

struct MixedCandidate {
  int target = 0, source = 0;
  int parent = -1;            // nearest candidate ancestor in the survey, -1 for none
  bool smoothAllowed = false;  // separated, far pass cheaper than P2P
  float zeroError = 0.0f, smoothError = 0.0f;  // per receiver, the estimates above
  float farCost = 0.0f;       // the pair's own far pass, in P2P pairs (when smoothAllowed)
  double work = 0.0;          // the exact refinement's cost: own products, then (after mixedPriorities) the subtree's
};

// The smooth model is offered only where its far pass costs less than
// the refinement it replaces (`work` after mixedPriorities).
inline bool smoothPays(const MixedCandidate& c) { return c.smoothAllowed && c.work > c.farCost; }

// The two estimates of the header, per receiver of the target.
struct ErrorEstimates {
  double zero, smooth;
};
ErrorEstimates mixedErrorEstimates(const NodeBoxes& boxes, int target, int source, const PairBounds& pair,
                                   double sourceWeight);

// Candidates in survey order (a parent before its children): adds each
// candidate's work to its parent's, bottom up, and returns the priorities.
std::vector<double> mixedPriorities(std::vector<MixedCandidate>& candidates, const BoxTree& tree);

// The treatments the plan admitted, by pairKey(target, source).
using MixedPlan = std::unordered_map<std::uint64_t, MixedPairBudget::Treatment>;
inline std::uint64_t pairKey(int target, int source) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(target)) << 32) | static_cast<std::uint32_t>(source);
}

// Spends `budget` on the candidates in descending priority (ties: survey
// order), those of priority > 0 only (the others save nothing); see the
// header. The plan holds absorbed pairs too. Adds its wall seconds to *screen, *check and
// *admit (parallel screens, parallel exact checks, serial reserves and
// admissions).
MixedPlan planMixedPairs(MixedPairBudget& budget, const std::vector<MixedCandidate>& candidates,
                         const std::vector<double>& priorities, double* screenSeconds, double* checkSeconds,
                         double* admitSeconds);

}  // namespace radfmm
