#include "visibility/support_tree.hpp"

#include <algorithm>
#include <limits>

namespace radfmm {

namespace {

// Points per leaf: a leaf's scan costs about as much as descending a level.
constexpr int kLeafSize = 16;

}  // namespace

SupportTree::SupportTree(std::vector<Vec3> points) : points_(std::move(points)) {
  // Each point once: a mesh's vertices come once per triangle (about six
  // copies each on a closed surface), and a support query's answer does not
  // depend on copies, only its cost
  const auto less = [](const Vec3& a, const Vec3& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() != b.y() ? a.y() < b.y() : a.z() < b.z();
  };
  // (already so when welded: visibility/closed_convexity.hpp)
  if (!std::is_sorted(points_.begin(), points_.end(), less)) std::sort(points_.begin(), points_.end(), less);
  points_.erase(std::unique(points_.begin(), points_.end()), points_.end());
  if (!points_.empty()) build(0, static_cast<int>(points_.size()));
}

int SupportTree::build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  Vec3 lo = points_[static_cast<std::size_t>(begin)], hi = lo;
  for (int k = begin; k < end; ++k) {
    lo = lo.cwiseMin(points_[static_cast<std::size_t>(k)]);
    hi = hi.cwiseMax(points_[static_cast<std::size_t>(k)]);
  }
  Node node;
  node.centre = 0.5 * (lo + hi);
  for (int k = begin; k < end; ++k) {
    node.radius = std::max(node.radius, (points_[static_cast<std::size_t>(k)] - node.centre).norm());
  }
  node.begin = begin;
  node.end = end;
  if (end - begin > kLeafSize) {
    // Median split along the widest axis
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const int mid = begin + (end - begin) / 2;
    std::nth_element(points_.begin() + begin, points_.begin() + mid, points_.begin() + end,
                     [axis](const Vec3& a, const Vec3& b) { return a[axis] < b[axis]; });
    node.left = build(begin, mid);
    node.right = build(mid, end);
  }
  nodes_[static_cast<std::size_t>(id)] = node;
  return id;
}

double SupportTree::maxAlong(const Vec3& u) const {
  double best = -std::numeric_limits<double>::infinity();
  if (points_.empty()) return best;
  const double norm = u.norm();
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& node = nodes_[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (u.dot(node.centre) + node.radius * norm <= best) continue;
    if (node.left < 0) {
      for (int k = node.begin; k < node.end; ++k) {
        best = std::max(best, u.dot(points_[static_cast<std::size_t>(k)]));
      }
      continue;
    }
    // The more promising child last, so that it is searched first
    const Node& l = nodes_[static_cast<std::size_t>(node.left)];
    const Node& r = nodes_[static_cast<std::size_t>(node.right)];
    const bool leftFirst = u.dot(l.centre) + l.radius * norm > u.dot(r.centre) + r.radius * norm;
    stack.push_back(leftFirst ? node.right : node.left);
    stack.push_back(leftFirst ? node.left : node.right);
  }
  return best;
}

bool SupportTree::anyAbove(const Vec3& u, double bound) const {
  if (points_.empty()) return false;
  const double norm = u.norm();
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& node = nodes_[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (u.dot(node.centre) + node.radius * norm <= bound) continue;
    if (node.left < 0) {
      for (int k = node.begin; k < node.end; ++k) {
        if (u.dot(points_[static_cast<std::size_t>(k)]) > bound) return true;
      }
      continue;
    }
    stack.push_back(node.left);
    stack.push_back(node.right);
  }
  return false;
}

}  // namespace radfmm
