#pragma once
// Array types shared by every layer. Per-patch fields are Eigen matrices with
// one row per patch; column-major storage makes each column (a coordinate or
// a colour channel) contiguous, i.e. structure-of-arrays for the hot loops.

#include <Eigen/Dense>

namespace radfmm {

using Index = Eigen::Index;
using Vec3 = Eigen::Vector3d;

// #N by 3: one RGB triple (or one 3-vector) per patch.
using RgbField = Eigen::Matrix<double, Eigen::Dynamic, 3>;
using Vec3Field = Eigen::Matrix<double, Eigen::Dynamic, 3>;

}  // namespace radfmm
