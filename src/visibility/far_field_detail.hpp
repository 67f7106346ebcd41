#pragma once
// The far-field classifier's own data (far_field_classifier.hpp), shared by
// its three files: the classifier and its rays (far_field_classifier.cpp),
// the culling proof (far_field_culling.cpp) and the no-ray hidden proofs
// (far_field_hidden_proofs.cpp). Included by those files only.

#include <array>
#include <vector>

#include "visibility/far_field_classifier.hpp"

namespace radfmm {

// The audit's slack for vertices on a plane (occlusion_audit.cpp), in
// kernel-frame units.
inline constexpr double kPlaneTolerance = 1e-9;

// A binary tree of bounding spheres over one shape's triangles.
struct FarFieldClassifier::SphereTree {
  struct Node {
    Vec3 centre = Vec3::Zero();
    double radius = 0.0;
    Vec3 nlo = Vec3::Zero(), nhi = Vec3::Zero();  // the box of its triangles' normals
    int begin = 0, end = 0, left = -1, right = -1;
  };
  std::vector<Vec3> centre;
  std::vector<double> radius;
  std::vector<Vec3> normal;     // each triangle's plane: normal . x = offset
  std::vector<double> offset;
  std::vector<Node> nodes;

  void build() {
    if (!centre.empty()) make(0, static_cast<int>(centre.size()));
  }

  int make(int begin, int end);

  // Whether every triangle of node n has all corners on one closed side
  // of its plane, by bounds: h = n_k . (x - a_k) for a vertex a_k of
  // triangle k is n_k . (x - c) within the node's radius of it, and
  // n_k . (x - c) lies in the range of the node's normal box.
  static bool oneSide(const Node& n, const std::array<Vec3, 16>& corners);

  // Whether some triangle's sphere meets the capsule of radius r around
  // [p, q] while its plane has some of `corners` (the two groups' boxes)
  // strictly on either side: a triangle whose plane has both boxes on one
  // closed side meets a segment between them only where the segment
  // touches the plane, at an end (its own patch or one coplanar with it,
  // within the untraced ends' margin) or along it (both patches in the
  // plane: no exchange), so it cuts none (a room's nearly planar wall
  // against the pairs in front of it).
  bool reaches(const Vec3& p, const Vec3& q, double r, const std::array<Vec3, 16>& corners) const;
};

struct FarFieldClassifier::Group {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the vertices' bounding box, kernel frame
  Vec3 centre = Vec3::Zero();  // of the vertices' bounding box, kernel frame
  double radius = 0.0;         // to the farthest vertex
  std::vector<int> shapes;     // ascending, distinct
  std::vector<Index> samples;  // patch ids
};

// The eight corners of a box.
inline std::array<Vec3, 8> boxCorners(const Vec3& lo, const Vec3& hi) {
  std::array<Vec3, 8> c;
  for (int k = 0; k < 8; ++k) {
    c[static_cast<std::size_t>(k)] = Vec3(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]);
  }
  return c;
}

}  // namespace radfmm
