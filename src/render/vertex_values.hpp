#pragma once
// Per-patch values spread to the mesh's vertices for smooth shading: each
// vertex takes the area-weighted mean of the faces around it,
//     value(v) = sum_{f ni v} A_f value(f) / sum_{f ni v} A_f .
// The generator shares vertices only within a shape, so colours never bleed
// from one shape (a red wall) into the next (the white floor).

#include "core/types.hpp"

namespace radfmm {

// faces #F by 3 (rows of a #vertexCount vertex list), faceArea #F,
// faceValue #F by 3; returns #vertexCount by 3 (0 at vertices of no face).
RgbField areaWeightedVertexValues(Index vertexCount,
                                  const Eigen::Matrix<int, Eigen::Dynamic, 3>& faces,
                                  const Eigen::VectorXd& faceArea, const RgbField& faceValue);

}  // namespace radfmm
