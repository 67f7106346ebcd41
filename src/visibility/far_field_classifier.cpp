#include "visibility/far_field_classifier.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace radfmm {

FarClassCounts& FarClassCounts::operator+=(const FarClassCounts& o) {
  interactions += o.interactions;
  culled += o.culled;
  visible += o.visible;
  hidden += o.hidden;
  partial += o.partial;
  rays += o.rays;
  return *this;
}

namespace {

// The audit's slack for vertices on a plane (occlusion_audit.cpp), in
// kernel-frame units.
constexpr double kPlaneTolerance = 1e-9;

// Distance from x to the segment [p, q].
double distanceToSegment(const Vec3& x, const Vec3& p, const Vec3& q) {
  const Vec3 d = q - p;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((x - p).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p + t * d - x).norm();
}

}  // namespace

// A binary tree of bounding spheres over one shape's triangles.
struct FarFieldClassifier::SphereTree {
  struct Node {
    Vec3 centre = Vec3::Zero();
    double radius = 0.0;
    int begin = 0, end = 0, left = -1, right = -1;
  };
  std::vector<Vec3> centre;
  std::vector<double> radius;
  std::vector<Node> nodes;

  void build() {
    if (!centre.empty()) make(0, static_cast<int>(centre.size()));
  }

  int make(int begin, int end) {
    Node node;
    node.begin = begin;
    node.end = end;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int k = begin; k < end; ++k) {
      lo = lo.cwiseMin(centre[static_cast<std::size_t>(k)]);
      hi = hi.cwiseMax(centre[static_cast<std::size_t>(k)]);
    }
    node.centre = 0.5 * (lo + hi);
    for (int k = begin; k < end; ++k) {
      node.radius = std::max(node.radius, (centre[static_cast<std::size_t>(k)] - node.centre).norm() +
                                              radius[static_cast<std::size_t>(k)]);
    }
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(node);
    if (end - begin > 4) {
      int axis = 0;
      (hi - lo).maxCoeff(&axis);
      std::vector<int> order(static_cast<std::size_t>(end - begin));
      std::iota(order.begin(), order.end(), begin);
      const int mid = (end - begin) / 2;
      std::nth_element(order.begin(), order.begin() + mid, order.end(), [&](int a, int b) {
        return centre[static_cast<std::size_t>(a)][axis] < centre[static_cast<std::size_t>(b)][axis];
      });
      std::vector<Vec3> c;
      std::vector<double> r;
      for (int k : order) {
        c.push_back(centre[static_cast<std::size_t>(k)]);
        r.push_back(radius[static_cast<std::size_t>(k)]);
      }
      std::copy(c.begin(), c.end(), centre.begin() + begin);
      std::copy(r.begin(), r.end(), radius.begin() + begin);
      const int left = make(begin, begin + mid);
      const int right = make(begin + mid, end);
      nodes[static_cast<std::size_t>(id)].left = left;
      nodes[static_cast<std::size_t>(id)].right = right;
    }
    return id;
  }

  // Whether some triangle's sphere meets the capsule of radius r around [p, q].
  bool reaches(const Vec3& p, const Vec3& q, double r) const {
    if (nodes.empty()) return false;
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const Node& n = nodes[static_cast<std::size_t>(stack.back())];
      stack.pop_back();
      if (distanceToSegment(n.centre, p, q) >= r + n.radius) continue;
      if (n.left < 0) {
        for (int k = n.begin; k < n.end; ++k) {
          if (distanceToSegment(centre[static_cast<std::size_t>(k)], p, q) <
              r + radius[static_cast<std::size_t>(k)]) {
            return true;
          }
        }
        continue;
      }
      stack.push_back(n.left);
      stack.push_back(n.right);
    }
    return false;
  }
};

struct FarFieldClassifier::Group {
  Vec3 centre = Vec3::Zero();  // of the vertices' bounding box, kernel frame
  double radius = 0.0;         // to the farthest vertex
  std::vector<int> shapes;     // ascending, distinct
  std::vector<Index> samples;  // patch ids
};

FarFieldClassifier::FarFieldClassifier(const Patches& patches, const OcclusionScene& scene,
                                       const OcclusionAudit& audit, std::vector<Index> ids,
                                       std::vector<Index> begin, const PairVisibility* visibility,
                                       std::function<bool(Index, Index)> mayExchange,
                                       std::function<bool(Index, Index)> nearTerms)
    : patches_(patches),
      visibility_(visibility),
      mayExchange_(std::move(mayExchange)),
      nearTerms_(std::move(nearTerms)),
      scene_(scene),
      audit_(audit),
      ids_(std::move(ids)),
      begin_(std::move(begin)) {
  const KernelFrame& frame = scene_.frame();
  const auto vertex = [&](Index i, int c) {
    return frame.fromWorld(Vec3(patches.vertices(i, 3 * c), patches.vertices(i, 3 * c + 1),
                                patches.vertices(i, 3 * c + 2)));
  };
  // One sphere per triangle, into its shape's tree
  shapeTrees_.resize(static_cast<std::size_t>(audit_.shapes));
  for (Index i = 0; i < patches.size(); ++i) {
    if (patches.shape[static_cast<std::size_t>(i)] >= audit_.shapes) {
      throw std::invalid_argument("FarFieldClassifier: a patch's shape is not in the audit");
    }
    const Vec3 a = vertex(i, 0), b = vertex(i, 1), c = vertex(i, 2);
    const Vec3 m = (a + b + c) / 3.0;
    SphereTree& t = shapeTrees_[static_cast<std::size_t>(patches.shape[static_cast<std::size_t>(i)])];
    t.centre.push_back(m);
    t.radius.push_back(std::max({(a - m).norm(), (b - m).norm(), (c - m).norm()}));
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (int s = 0; s < audit_.shapes; ++s) shapeTrees_[static_cast<std::size_t>(s)].build();
  // Each planar shape's plane (the audit's test: every vertex on the first
  // triangle's plane, every triangle facing its way)
  planes_.assign(static_cast<std::size_t>(audit_.shapes), Plane{});
  std::vector<int> first(static_cast<std::size_t>(audit_.shapes), -1);
  for (Index i = 0; i < patches.size(); ++i) {
    const auto s = static_cast<std::size_t>(patches.shape[static_cast<std::size_t>(i)]);
    Plane& p = planes_[s];
    const Vec3 n = patches.normal.row(i).transpose();
    if (first[s] < 0) {
      first[s] = static_cast<int>(i);
      p.planar = true;
      p.normal = n;
      p.offset = n.dot(vertex(i, 0));
    }
    for (int c = 0; c < 3; ++c) {
      p.planar = p.planar && std::abs(p.normal.dot(vertex(i, c)) - p.offset) <= kPlaneTolerance;
    }
    p.planar = p.planar && n.dot(p.normal) > 0.0;
  }

  // Each group's sphere, shapes and sample patches
  const int count = groups();
  groupData_.resize(static_cast<std::size_t>(std::max(count, 0)));
  static const std::array<Vec3, 8> diagonals = {
      Vec3(1, 1, 1),  Vec3(1, 1, -1),  Vec3(1, -1, 1),  Vec3(1, -1, -1),
      Vec3(-1, 1, 1), Vec3(-1, 1, -1), Vec3(-1, -1, 1), Vec3(-1, -1, -1)};
#pragma omp parallel for schedule(dynamic, 16)
  for (int g = 0; g < count; ++g) {
    Group& out = groupData_[static_cast<std::size_t>(g)];
    const std::span<const Index> members = group(g);
    if (members.empty()) continue;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    Vec3 mean = Vec3::Zero();
    for (Index i : members) {
      for (int c = 0; c < 3; ++c) {
        lo = lo.cwiseMin(vertex(i, c));
        hi = hi.cwiseMax(vertex(i, c));
      }
      mean += frame.fromWorld(patches.centre.row(i).transpose());
      out.shapes.push_back(patches.shape[static_cast<std::size_t>(i)]);
    }
    mean /= static_cast<double>(members.size());
    out.centre = 0.5 * (lo + hi);
    for (Index i : members) {
      for (int c = 0; c < 3; ++c) out.radius = std::max(out.radius, (vertex(i, c) - out.centre).norm());
    }
    std::sort(out.shapes.begin(), out.shapes.end());
    out.shapes.erase(std::unique(out.shapes.begin(), out.shapes.end()), out.shapes.end());
    // Samples: the extreme centroids along the diagonals, and the one nearest the mean
    std::array<Index, 9> pick;
    std::array<double, 9> best;
    best.fill(-std::numeric_limits<double>::infinity());
    for (Index i : members) {
      const Vec3 c = frame.fromWorld(patches.centre.row(i).transpose());
      for (std::size_t d = 0; d < diagonals.size(); ++d) {
        if (const double s = diagonals[d].dot(c); s > best[d]) {
          best[d] = s;
          pick[d] = i;
        }
      }
      if (const double s = -(c - mean).squaredNorm(); s > best[8]) {
        best[8] = s;
        pick[8] = i;
      }
    }
    out.samples.assign(pick.begin(), pick.end());
    std::sort(out.samples.begin(), out.samples.end());
    out.samples.erase(std::unique(out.samples.begin(), out.samples.end()), out.samples.end());
  }
}

FarFieldClassifier::~FarFieldClassifier() = default;

std::span<const Index> FarFieldClassifier::group(int g) const {
  const auto first = static_cast<std::size_t>(begin_[static_cast<std::size_t>(g)]);
  const auto last = static_cast<std::size_t>(begin_[static_cast<std::size_t>(g) + 1]);
  return {ids_.data() + first, last - first};
}

// Whether group g has vertices strictly on both sides of planar shape s's
// plane (wholly behind it, g faces no patch of s: nothing to cut).
bool FarFieldClassifier::straddles(int g, int s) const {
  const Plane& p = planes_[static_cast<std::size_t>(s)];
  const Group& gr = groupData_[static_cast<std::size_t>(g)];
  if (std::abs(p.normal.dot(gr.centre) - p.offset) > gr.radius + kPlaneTolerance) return false;
  const KernelFrame& frame = scene_.frame();
  bool below = false, above = false;
  for (Index i : group(g)) {
    for (int c = 0; c < 3; ++c) {
      const Vec3 v = frame.fromWorld(Vec3(patches_.vertices(i, 3 * c), patches_.vertices(i, 3 * c + 1),
                                          patches_.vertices(i, 3 * c + 2)));
      const double h = p.normal.dot(v) - p.offset;
      below = below || h < -kPlaneTolerance;
      above = above || h > kPlaneTolerance;
      if (below && above) return true;
    }
  }
  return false;
}

std::vector<int> FarFieldClassifier::cuttersOf(int a, int b) const {
  std::vector<int> out;
  for (int s : groupData_[static_cast<std::size_t>(a)].shapes) {
    for (int t : groupData_[static_cast<std::size_t>(b)].shapes) {
      const auto& c = audit_.cuttersOf(s, t);
      out.insert(out.end(), c.begin(), c.end());
    }
  }
  // The audit clears a pair's own shapes for segments between facing
  // points; a triangle that runs behind the other shape's plane (a floor
  // triangle under a block's side) has sample points that do not face it,
  // and there the shape itself may cut. A non-planar shape of its own is
  // the audit's cutter already.
  for (const auto& [g, other] : {std::pair{a, b}, std::pair{b, a}}) {
    for (int s : groupData_[static_cast<std::size_t>(other)].shapes) {
      if (planes_[static_cast<std::size_t>(s)].planar && straddles(g, s)) out.push_back(s);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool FarFieldClassifier::culled(int a, int b) const {
  const Group& ga = groupData_[static_cast<std::size_t>(a)];
  const Group& gb = groupData_[static_cast<std::size_t>(b)];
  const double r = std::max(ga.radius, gb.radius);
  for (int o : cuttersOf(a, b)) {
    if (shapeTrees_[static_cast<std::size_t>(o)].reaches(ga.centre, gb.centre, r)) return false;
  }
  return true;
}

FarClass FarFieldClassifier::classify(int a, int b, FarClassCounts& counts) const {
  ++counts.interactions;
  if (culled(a, b)) {
    ++counts.culled;
    return FarClass::Visible;
  }
  // One centroid segment per sample pair that faces (the point rule's
  // test: each centre in front of the other's plane)
  std::vector<SegmentQuery> queries;
  const auto facing = [&](Index i, Index j) {
    double hi = 0.0, hj = 0.0;
    for (int d = 0; d < 3; ++d) {
      const double e = patches_.centre(j, d) - patches_.centre(i, d);
      hi += patches_.normal(i, d) * e;
      hj -= patches_.normal(j, d) * e;
    }
    return hi > 0.0 && hj > 0.0;
  };
  for (Index i : groupData_[static_cast<std::size_t>(a)].samples) {
    for (Index j : groupData_[static_cast<std::size_t>(b)].samples) {
      if (i == j || !facing(i, j)) continue;
      queries.push_back(scene_.query(i, patches_.centre.row(i).transpose(), j,
                                     patches_.centre.row(j).transpose()));
    }
  }
  if (queries.empty()) {  // no sample pair faces: nothing proved either way
    ++counts.partial;
    return FarClass::Partial;
  }
  std::vector<std::uint8_t> hit(queries.size());
  scene_.occluded(queries, hit);
  counts.rays += static_cast<long long>(queries.size());
  const auto cut = std::count(hit.begin(), hit.end(), std::uint8_t{1});
  if (cut < static_cast<long>(hit.size())) {
    ++counts.partial;
    return FarClass::Partial;
  }
  // Every sample segment cut. Hidden only when exact: the per-pair rule's
  // own k segments cut for every pair that may exchange light, so that
  // dropping the pair changes nothing the per-pair rule would give. (A
  // sampled test was not enough: the centroids and corner quarters of each
  // patch against the other box's samples called pairs hidden that the
  // rule sees a little of, 7.0e-3 of error on scene C at N = 2,034 against
  // direct with k = 16.) The rays are the ones a partial pair costs anyway.
  if (!visibility_) {
    ++counts.partial;
    return FarClass::Partial;
  }
  queries.clear();
  for (Index i : group(a)) {
    for (Index j : group(b)) {
      if (i == j || (mayExchange_ && !mayExchange_(i, j) && !mayExchange_(j, i))) continue;
      // A shape pair the audit clears keeps V = 1 in the per-pair rule: it
      // exchanges light whatever the rays say, so the pair is not hidden
      // ... and one with near-field terms keeps them whatever the lists say
      if (!audit_.needs(patches_.shape[static_cast<std::size_t>(i)],
                        patches_.shape[static_cast<std::size_t>(j)]) ||
          (nearTerms_ && (nearTerms_(i, j) || nearTerms_(j, i)))) {
        ++counts.partial;
        return FarClass::Partial;
      }
      visibility_->appendQueries(std::min(i, j), std::max(i, j), queries);
    }
  }
  hit.assign(queries.size(), 0);
  scene_.occluded(queries, hit);
  counts.rays += static_cast<long long>(queries.size());
  if (std::count(hit.begin(), hit.end(), std::uint8_t{1}) == static_cast<long>(hit.size())) {
    ++counts.hidden;
    return FarClass::Hidden;
  }
  ++counts.partial;
  return FarClass::Partial;
}

}  // namespace radfmm
