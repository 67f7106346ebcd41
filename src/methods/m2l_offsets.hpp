#pragma once
// How often mlfmm's M2L operators repeat (issue 11, part 5): the anchors
// (PVFMM, exafmm-t, ScalFMM) precompute one M2L operator per relative offset
// of two equal nodes and apply it batched, which pays only where many far
// entries share an operator. The operator of an entry (target T, source S)
// is a function of (c_S - c_T, h_S, h_T) alone (methods/m2l_kernel.hpp), so
// entries share one exactly when those agree:
//
//   absolute    (c_S - c_T, h_S, h_T): the "(level, offset)" key; in one
//               normal class's octree, h is set by the level
//   scale-free  ((c_S - c_T) / h_T, h_S / h_T): T is homogeneous of degree
//               -2, so one operator scaled by h_T^-2 serves every level
//   symmetric   the scale-free key up to the 48 signed permutations of the
//               axes, which map the Chebyshev grid onto itself (what PVFMM's
//               and exafmm-t's cube symmetries reduce to)
//
// The normal-split forest (boxes/normal_split.hpp) gives each class its own
// bounding cube unless the cube is shared (the per-offset default), so two
// nodes of different classes have offsets on no common lattice: such
// entries repeat only by accident. sameClassEntries
// counts the entries whose two nodes share a class (and so a lattice).

#include <array>
#include <cstdint>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <span>

#include "boxes/box_tree.hpp"
#include "boxes/interaction_lists.hpp"

namespace radfmm {

// Offsets compared in units of h_T, rounded to this resolution: equal
// offsets on one lattice differ by rounding (1e-16 relative) only, offsets
// of different lattices by far more than it in all but coincidences.
constexpr double kOffsetKeyResolution = 1e-6;

// The scale-free key of entry (target, source): offset / h_T per axis and
// h_S / h_T, each rounded to kOffsetKeyResolution. Entries with equal keys
// have one operator, scaled by h_T^-2 (methods/m2l_kernel.hpp).
using M2lKey = std::array<std::int64_t, 4>;
M2lKey scaleFreeKey(const BoxTree& tree, int target, int source);

struct M2lOffsetCount {
  Index entries = 0;
  Index absoluteKeys = 0, scaleFreeKeys = 0, symmetricKeys = 0;  // distinct keys of each kind
  Index entriesSharingKey = 0;   // entries whose scale-free key some other entry has
  Index largestKeyEntries = 0;   // entries of the most common scale-free key
  Index sameClassEntries = 0;    // entries whose two nodes are in one normal class
  Index largestSymmetricKeyEntries = 0;  // entries of the most common symmetric key
};

// far: per target node, its M2L sources (DualTreeLists::far). classBegin:
// the first node of each normal class, ascending (NormalSplitTree::roots;
// {0} for a single tree).
M2lOffsetCount countM2lOffsets(const BoxTree& tree, const InteractionList& far, std::span<const int> classBegin);

// The metrics' "m2l_offsets": the counts, and what one dense operator per
// distinct key would hold at `bytesPerKey` each.
nlohmann::json toJson(const M2lOffsetCount& c, std::size_t bytesPerKey);

}  // namespace radfmm
