#include "visibility/far_field_classifier.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "visibility/far_field_detail.hpp"

namespace radfmm {

FarClassCounts& FarClassCounts::operator+=(const FarClassCounts& o) {
  interactions += o.interactions;
  culled += o.culled;
  visible += o.visible;
  hidden += o.hidden;
  provedHidden += o.provedHidden;
  partial += o.partial;
  rays += o.rays;
  return *this;
}

FarFieldClassifier::FarFieldClassifier(const Patches& patches, const OcclusionScene& scene,
                                       const OcclusionAudit& audit, std::vector<Index> ids,
                                       std::vector<Index> begin, const PairVisibility* visibility,
                                       std::function<bool(Index, Index)> mayExchange,
                                       std::function<bool(Index, Index)> nearTerms, double nearReach)
    : patches_(patches),
      visibility_(visibility),
      mayExchange_(std::move(mayExchange)),
      nearTerms_(std::move(nearTerms)),
      nearReach_(nearReach),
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
    const Vec3 n = patches.normal.row(i).transpose();
    t.normal.push_back(n);
    t.offset.push_back(n.dot(a));
    t.corner.push_back({a, b, c});
    t.id.push_back(i);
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
  convexPolygons();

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
    out.lo = lo;
    out.hi = hi;
    out.centre = 0.5 * (lo + hi);
    for (Index i : members) {
      for (int c = 0; c < 3; ++c) {
        out.vertices.push_back(vertex(i, c));
        out.radius = std::max(out.radius, (out.vertices.back() - out.centre).norm());
      }
    }
    // Distinct vertices (neighbouring patches share theirs), for culling's
    // plane tests, and each patch's three among them
    const auto before = [&](std::uint32_t i, std::uint32_t j) {
      const Vec3 &x = out.vertices[i], &y = out.vertices[j];
      return x[0] < y[0] || (x[0] == y[0] && (x[1] < y[1] || (x[1] == y[1] && x[2] < y[2])));
    };
    std::vector<std::uint32_t> order(out.vertices.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), before);
    std::vector<Vec3> distinct;
    std::vector<std::uint32_t> slot(order.size());
    for (std::uint32_t k : order) {
      if (distinct.empty() || distinct.back() != out.vertices[k]) distinct.push_back(out.vertices[k]);
      slot[k] = static_cast<std::uint32_t>(distinct.size() - 1);
    }
    out.triangles.resize(members.size());
    for (std::size_t m = 0; m < members.size(); ++m) {
      out.triangles[m] = {slot[3 * m], slot[3 * m + 1], slot[3 * m + 2]};
    }
    out.vertices = std::move(distinct);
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

FarClass FarFieldClassifier::classify(int a, int b, FarClassCounts& counts,
                                      long long exactPairsCap) const {
  ++counts.interactions;
  if (culled(a, b)) {
    ++counts.culled;
    return FarClass::Visible;
  }
  if (visibility_ && provedHidden(a, b)) {
    ++counts.hidden;
    ++counts.provedHidden;
    return FarClass::Hidden;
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
  const auto pairs = static_cast<long long>(group(a).size()) * static_cast<long long>(group(b).size());
  if (!visibility_ || (exactPairsCap >= 0 && pairs > exactPairsCap)) {
    ++counts.partial;
    return FarClass::Partial;
  }
  // Traced in chunks: the first free segment ends the check (partial)
  constexpr std::size_t kChunk = 4096;
  const auto allCut = [&] {
    hit.assign(queries.size(), 0);
    scene_.occluded(queries, hit);
    counts.rays += static_cast<long long>(queries.size());
    queries.clear();
    return std::count(hit.begin(), hit.end(), std::uint8_t{1}) == static_cast<long>(hit.size());
  };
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
      if (queries.size() >= kChunk && !allCut()) {
        ++counts.partial;
        return FarClass::Partial;
      }
    }
  }
  if (allCut()) {
    ++counts.hidden;
    return FarClass::Hidden;
  }
  ++counts.partial;
  return FarClass::Partial;
}

}  // namespace radfmm
