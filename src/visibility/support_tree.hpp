#pragma once
// Support queries over a point set, max_x u.x, in a binary tree of
// bounding spheres: the audit of --visibility auto (occlusion_audit) asks
// them for every triangle of a shape and for many directions, and the tree
// answers in about log(#points) where a scan takes #points (scene A at
// N = 1e5: the audit 6.2 s by scanning).

#include <vector>

#include "core/types.hpp"

namespace radfmm {

class SupportTree {
 public:
  explicit SupportTree(std::vector<Vec3> points);

  bool empty() const { return points_.empty(); }
  // max over the points of u.x (u need not be unit); -inf when empty.
  double maxAlong(const Vec3& u) const;
  // Whether some point has u.x > bound; stops at the first.
  bool anyAbove(const Vec3& u, double bound) const;

 private:
  struct Node {
    Vec3 centre;
    double radius = 0.0;
    int begin = 0, end = 0;     // points_[begin, end)
    int left = -1, right = -1;  // children, -1 at a leaf
  };
  int build(int begin, int end);

  std::vector<Vec3> points_;
  std::vector<Node> nodes_;
};

}  // namespace radfmm
