#pragma once
// A P2P list's source leaves by the plane they lie in (kernel/p2p_flat.hpp):
// the flat leaves (methods/flat_leaves.hpp) of each coordinate plane and
// normal sign get a list of their own, gathered by the in-plane kernel,
// and every other source stays in the general list. Each target's sources
// keep their order within each list.

#include <array>
#include <vector>

#include "boxes/interaction_lists.hpp"
#include "kernel/p2p_flat.hpp"
#include "methods/flat_leaves.hpp"
#include "methods/planar_nodes.hpp"

namespace radfmm {

struct InPlaneLists {
  InteractionList general;
  std::vector<SourcePlane> planes;     // the planes with sources, at most 6
  std::vector<InteractionList> lists;  // one per plane
};

// Splits `list` (over `nodes` nodes) by its sources' planes: a flat leaf
// of axis k whose planar normal is +-e_k (within 1e-6) goes to the list of
// (k, sign).
InPlaneLists splitByPlane(const InteractionList& list, int nodes, const FlatLeaves& flat,
                          const PlanarNodes& planar);

}  // namespace radfmm
