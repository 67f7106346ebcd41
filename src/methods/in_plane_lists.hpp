#pragma once
// A P2P list's source leaves by the plane they lie in (kernel/p2p_in_plane.hpp):
// the flat leaves (methods/flat_leaves.hpp) whose normal is +-e_k for their
// flat axis k get a list per (k, sign), gathered by the in-plane kernel,
// and every other source stays in the general list. Each target's sources
// keep their order within each list.

#include <vector>

#include "boxes/interaction_lists.hpp"
#include "kernel/p2p_in_plane.hpp"
#include "methods/flat_leaves.hpp"
#include "methods/planar_nodes.hpp"

namespace radfmm {

struct InPlaneList {
  SourcePlane plane;
  InteractionList list;
};

struct InPlaneLists {
  InteractionList general;
  std::vector<InPlaneList> planes;  // the planes with sources, at most 6
};

// Splits `list` by its sources' planes. A flat leaf of axis k goes to the
// list of (k, sign n_k) when its planar normal's other two components are
// at most kPlanarNormalTolerance (its rows' normals are then within twice
// that of sign e_k, and their moments' out-of-plane parts as small
// relatively): a flat axis is found from the rows' coordinates alone, so a
// leaf of one tilted patch is flat on some axis but stays general.
InPlaneLists splitByPlane(const InteractionList& list, const FlatLeaves& flat,
                          const PlanarNodes& planar);

}  // namespace radfmm
