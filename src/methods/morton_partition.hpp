#pragma once
// What a distributed mlfmm would exchange (issue 13, part 7; the report's
// section "Beyond one machine"). Not a distributed FMM: counts, from the
// tree and lists one process built, of what each of P ranks would compute
// and what it would need from the others, for the report's cost model.
//
// The partition: the leaves in tree row order (each normal class's Morton
// curve, class after class: boxes/normal_split.hpp) cut into P contiguous
// runs of about equal estimated work (a leaf's P2P pairs, its M2P
// evaluations, its patches' share of the M2L and P2L work of the nodes
// above it, in P2P pair units as dual_tree.hpp prices them). A node then
// belongs to the ranks holding its rows: one rank, or a contiguous range
// (the "shared" nodes near the top of the tree, which every owner computes
// for its own part, as in the locally essential trees of PVFMM and exafmm).
//
// Rank r's locally essential tree is its own nodes plus what its targets'
// lists name elsewhere: the multipoles of M2L and M2P sources that are not
// wholly r's (9 P values each: 3 channels x 3 components per
// interpolation point), and the patches of P2P and P2L sources held by
// other ranks (geometry once at setup, 3 radiosity values per apply).

#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

#include "boxes/box_tree.hpp"
#include "methods/dual_tree.hpp"

namespace radfmm {

// One rank's share: of each apply stage's work (its work over the one
// process's, so that the shares of a stage add up to 1 plus what shared
// nodes repeat), and its locally essential tree's remote part.
struct RankShare {
  Index rows = 0;                              // patches owned
  double p2p = 0, m2l = 0, m2p = 0, p2l = 0;   // stage shares
  double m2m = 0;                              // nodes' share, for M2M and L2L
  Index remoteMultipoles = 0;                  // distinct source nodes not wholly its own
  Index remotePatches = 0;                     // distinct source rows held elsewhere
  Index sharedNodes = 0;                       // its nodes that other ranks also hold
  int peers = 0;                               // ranks it receives from
};

struct PartitionEstimate {
  int ranks = 0;
  std::vector<RankShare> perRank;
};

// ranks >= 1 (at most one per leaf: more ranks than leaves get empty
// parts). points: interpolation points per node; costs: those dualTreeLists
// made the lists with.
PartitionEstimate estimatePartition(const BoxTree& tree, const DualTreeLists& lists, int ranks,
                                    int points, const FarCosts& costs);

// The metrics' "partition": the estimate for a few P, powers of 2 up to 64
// (the report's "Beyond one machine" reads it), and the multipoles' size
// (9 values per interpolation point, `bytesPerValue` each).
nlohmann::json partitionJson(const BoxTree& tree, const DualTreeLists& lists, int points, const FarCosts& costs,
                             std::size_t bytesPerValue);

}  // namespace radfmm
