#pragma once
// The scene as flat patch data (method.md, section 1): one row per triangle,
// in the order the scene generator made them (the patch id).

#include <string>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

struct Patches {
  Vec3Field centre;    // #N by 3, c_i = mean of the three vertices (world units)
  Vec3Field normal;    // #N by 3, unit n_i, (v1-v0) x (v2-v0) normalised
  Eigen::VectorXd area;  // #N, A_i = |(v1-v0) x (v2-v0)| / 2
  RgbField rho;        // #N by 3, reflectance, each in [0, 1)
  RgbField emission;   // #N by 3, E_i >= 0, power per unit area
  Eigen::Matrix<double, Eigen::Dynamic, 9> vertices;  // #N by 9: v0, v1, v2
  std::vector<int> shape;  // #N, index of the scene shape the patch belongs to

  Index size() const { return centre.rows(); }
};

// Builds patch data from triangles (#N by 9 vertex rows), computing centres,
// normals and areas. A triangle whose area is not positive relative to its
// size (degenerate) is an InputError naming `shapeNames[shape[i]]`.
Patches makePatches(const Eigen::Matrix<double, Eigen::Dynamic, 9>& vertices,
                    const RgbField& rho, const RgbField& emission, std::vector<int> shape,
                    const std::vector<std::string>& shapeNames);

// The frame in which kernels run: centres are taken relative to `origin` and
// divided by `scale` (half the largest extent of the centres' bounding box),
// areas divided by scale^2. The form factor is dimensionless, so this changes
// no result, but keeps r^4 away from float under- and overflow for scenes in
// any unit (a scene scaled by 1e-8 or 1e8 gives the same F).
// fromWorld and areaFromWorld are the one definition of the transform: every
// kernel's inputs (point clouds, box layouts, near-field triangles) go
// through them, so that the same pair gives the same bits in every method.
struct KernelFrame {
  Vec3 origin = Vec3::Zero();
  double scale = 1.0;

  // Division, not multiplication by 1 / scale: the box grids were built so
  // first, and a centre on a cell face must stay in its box.
  Vec3 fromWorld(const Vec3& p) const { return (p - origin) / scale; }
  double areaFromWorld(double a) const { return a / (scale * scale); }
};
KernelFrame kernelFrame(const Patches& patches);

}  // namespace radfmm
