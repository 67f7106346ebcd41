#pragma once
// Proxy and check surfaces of the kernel-independent FMM (method.md,
// section 3): small sets of triangles, each with a centre, unit normal and
// area, in the kernel frame (scene/patches.hpp). The same type carries a
// box's own patches when they act as sources or receivers of a fit.
// Builders: surfaces/icosahedral_surface.hpp (spheres, whose triangles are
// carried as samples on the sphere), surfaces/box_surfaces.hpp (the four
// surfaces of a box by strategy), surfaces/covering_subset.hpp (subsets).

#include <string>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

struct Surface {
  Vec3Field centre;      // #S by 3
  Vec3Field normal;      // #S by 3, unit
  Eigen::VectorXd area;  // #S
  // Subset strategies: for each triangle, the index (into the box's patch
  // list given to the builder) of the patch it is. Empty for icosahedra.
  std::vector<Index> patch;

  Index size() const { return centre.rows(); }
};

// The strategies of method.md, section 3, by their CLI names.
enum class SProxyStrategy { Icosa, Subset };    // "icosa" | "subset"
enum class SCheckStrategy { Icosa, IcosaXyz };  // "icosa" | "icosa-xyz"
enum class RProxyStrategy { Icosa };            // "icosa"
enum class RCheckStrategy { Icosa, Subset };    // "icosa" | "subset"

}  // namespace radfmm
