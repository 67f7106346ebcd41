#pragma once
// The four surfaces of one box (method.md, section 3, with its Conventions):
// S-proxy and S-check for the box's S-expansion (its sources seen from far
// away), R-proxy and R-check for its R-expansion (the far field seen by its
// receivers).
//
// Facing: surfaces around the box that receive from it or send into it face
// the box (S-check, R-proxy); surfaces fitted tightly around the box's
// patches face outward (S-proxy icosa, R-check icosa). Counts are triangles:
// an icosahedral surface takes the smallest 20 * 4^k reaching the count.

#include "core/types.hpp"
#include "surfaces/surface.hpp"
#include "surfaces/surface_options.hpp"

namespace radfmm {

struct BoxPatches {
  Vec3 centre = Vec3::Zero();  // box centre, kernel frame
  double halfWidth = 0.0;      // h > 0
  // The box's own patches (centre, normal, area), kernel frame; not empty
  Surface patches;
};

// subset: the min(P, n) patches chosen by coveringSubset (lengthScale h),
//         with .patch their indices into box.patches;
// icosa:  an icosahedral surface of >= P triangles around the patches,
//         facing outward (tightSphere below).
Surface makeSProxy(const SurfaceOptions& o, const BoxPatches& box);

// icosa:     an icosahedral surface of >= M triangles centred on the box,
//            radius o.radius * h, facing the box centre;
// icosa-xyz: an icosahedral surface of >= ceil(M / 3) locations at the same
//            radius, each location carried by three co-located triangles
//            (consecutive rows, X then Y then Z) of the location's area, with
//            normal -sign(offset_a) e_a along each axis a, the offset being
//            the location minus the box centre: each faces the half-space
//            holding the box centre. Tie: where |offset_a| is below 1e-12 of
//            the radius (the location sits in the plane through the box
//            centre), the normal is +e_a; either sign sees half the box there.
//            M = 320 gives 320 locations, 960 triangles, as the seed's
//            "each of the ~320 triangles replaced by three".
Surface makeSCheck(const SurfaceOptions& o, const BoxPatches& box);

// icosa: an icosahedral surface of >= P triangles centred on the box, radius
//        o.radius * h, facing the box centre.
Surface makeRProxy(const SurfaceOptions& o, const BoxPatches& box);

// subset: the min(M, n) patches chosen by coveringSubset (lengthScale h),
//         with .patch their indices into box.patches;
// icosa:  an icosahedral surface of >= M triangles around the patches,
//         facing outward (tightSphere below).
Surface makeRCheck(const SurfaceOptions& o, const BoxPatches& box);

// The sphere "fitted tightly around the box's patches" of the icosa S-proxy
// and R-check: centred on the mean of the patch centres, with radius
// max_i(|c_i - centroid| + sqrt(A_i)), so that it encloses every patch
// (sqrt(A) exceeds the centroid-to-vertex distance of an equilateral
// triangle, 0.88 sqrt(A)). Exposed for tests.
struct Sphere {
  Vec3 centre;
  double radius;
};
Sphere tightSphere(const Surface& patches);

}  // namespace radfmm
