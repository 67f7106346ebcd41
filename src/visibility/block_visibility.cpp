// The rays of --visibility-grain block (methods/block_visibility_correction.hpp
// says what the grain computes with them), for one block at a time in
// place of k per patch pair (method.md, section 5):
//
//  - screenBlock screens the block of target group a's receivers
//    gathering group b: kScreenSegments segments per receiver, to sources
//    drawn by their F_ij (above the leaves: 64 receivers spread over a,
//    one segment each, to the first source it faces). All free: visible;
//    all cut: hidden (never above the leaves); else partly visible.
//  - sampledOcclusion draws k sources of b for one receiver i with
//    probability F_ij / F (stratified inversion of the cumulative F_ij in
//    b's order, which is the tree's Morton order, so the draws spread over
//    b, rotated by a hash of i and b) and traces one of the per-pair
//    rule's own segments of pair (i, j_r), its index hashed; every cut
//    draw becomes an entry -F / k at j_r.
//
// F_ij is the point rule on centroids (world frame, dimensionless);
// pairs of shapes the audit clears are not drawn (V = 1 there).
// Deterministic: the same block always gives the same draws.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <stdexcept>
#include <vector>

#include "visibility/far_field_classifier.hpp"

namespace radfmm {

namespace {

// A_i A_j cos_i cos_j / r^2 of patches i and j by their centroids, the
// point rule's pi A_i F_ij (0 where they do not face); symmetric.
double fluxWeight(const Patches& p, Index i, Index j) {
  double dot_i = 0.0, dot_j = 0.0, r2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double e = p.centre(j, d) - p.centre(i, d);
    dot_i += p.normal(i, d) * e;
    dot_j -= p.normal(j, d) * e;
    r2 += e * e;
  }
  if (!(dot_i > 0.0 && dot_j > 0.0 && r2 > 0.0)) return 0.0;
  return p.area(i) * p.area(j) * dot_i * dot_j / (r2 * r2);
}

// Whether the shape pair of patches i and j needs rays (the audit clears
// the others: V = 1 there)
bool needsRays(const OcclusionAudit& audit, const Patches& p, Index i, Index j) {
  return audit.needs(p.shape[static_cast<std::size_t>(i)], p.shape[static_cast<std::size_t>(j)]);
}

// The sources a receiver i draws from: those it faces (point rule) whose
// shape pair with i needs rays, with the running sum of their weight
// fluxWeight / divisor, in the sources' order; `cleared` set (and kept
// over calls) once i faces one the audit clears.
struct Draws {
  std::vector<double> cumulative;
  std::vector<Index> sources;
  bool cleared = false;

  double total() const { return cumulative.empty() ? 0.0 : cumulative.back(); }
  // The source whose interval of the running sum holds u in [0, total()]
  Index at(double u) const {
    const auto k = std::lower_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin();
    return sources[static_cast<std::size_t>(std::min(k, static_cast<std::ptrdiff_t>(sources.size()) - 1))];
  }
};

void fillDraws(const Patches& p, const OcclusionAudit& audit, Index i, std::span<const Index> sources,
               double divisor, Draws& out) {
  out.cumulative.clear();
  out.sources.clear();
  double total = 0.0;
  for (Index j : sources) {
    if (i == j) continue;
    const double w = fluxWeight(p, i, j) / divisor;
    if (w <= 0.0) continue;
    if (!needsRays(audit, p, i, j)) {
      out.cleared = true;
      continue;
    }
    total += w;
    out.cumulative.push_back(total);
    out.sources.push_back(j);
  }
}

// A spread screen's receiver looks this far along the sources for one it
// faces: enough for a node pair whose facing part is a few percent of it,
// and a bound on the screen's work (a facing pair's first try succeeds)
constexpr std::size_t kSpreadTries = 256;

// splitmix64's finaliser: a well-mixed 64-bit hash of x
std::uint64_t mix(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Segments per receiver in a leaf block's screen, to sources drawn at
// evenly shifted points of its F_ij. Scene D (the doorway), N = 5,046,
// mlfmm, k = 16, against direct with the same rays: max abs 0.17 with 1
// (a block called visible by one segment per receiver that a part of the
// doorway's wall hides), 0.10 with 2, 0.032 with 4, for 933, 1,075 and
// 1,302 rays per patch; scene C 0.033 with each (its largest error is the
// sampling's), 604 to 876 rays per patch. (Measured before the draws were
// rotated, f30cd58; with 4 and the rotation, C 0.052 and D 0.029.)
constexpr int kScreenSegments = 4;

}  // namespace

FarClass FarFieldClassifier::screenBlock(int a, int b, FarClassCounts& counts, int receivers) const {
  const bool spread = receivers > 0;
  if (!visibility_) throw std::logic_error("screenBlock needs the classifier's PairVisibility");
  // Segments from each receiver of a, to sources of b drawn by their F_ij
  // weight: a receiver that a shadow covers is seen (a flux-weighted draw
  // over the whole block missed the floor patches inside a block's
  // footprint: 0.14 of error on scene C, N = 5,048)
  std::vector<SegmentQuery> queries;
  Draws draws;  // draws.cleared: flux of a shape pair the audit clears, V = 1: never hidden
  int r = 0;
  const std::span<const Index> targets = group(a), all = group(b);
  // Every receiver, or at most `receivers` spread evenly over a's (Morton) order
  const std::size_t step = spread && targets.size() > static_cast<std::size_t>(receivers)
                               ? (targets.size() + static_cast<std::size_t>(receivers) - 1) /
                                     static_cast<std::size_t>(receivers)
                               : 1;
  for (std::size_t at = 0; at < targets.size(); at += step, ++r) {
    const Index i = targets[at];
    // A fixed low-discrepancy point per receiver (golden ratio steps)
    const double u = std::fmod(0.5 + (std::numbers::phi - 1.0) * r, 1.0);
    if (spread) {
      // Above the leaves: the first source from u on (of at most
      // kSpreadTries) that i faces and that needs rays, unweighted (a
      // screen looks for any cut segment; weighting every source would
      // cost |b| per receiver)
      const std::size_t first = static_cast<std::size_t>(u * static_cast<double>(all.size()));
      for (std::size_t t = 0; t < std::min(all.size(), kSpreadTries); ++t) {
        const Index j = all[(first + t) % all.size()];
        if (i != j && fluxWeight(patches_, i, j) > 0.0 && needsRays(audit_, patches_, i, j)) {
          visibility_->appendQuery(i, j, r % visibility_->samples(), queries);
          break;
        }
      }
      continue;
    }
    fillDraws(patches_, audit_, i, all, 1.0, draws);
    if (draws.sources.empty()) continue;
    for (int q = 0; q < kScreenSegments; ++q) {
      const double uq = std::fmod(u + static_cast<double>(q) / kScreenSegments, 1.0);
      visibility_->appendQuery(i, draws.at(uq * draws.total()), (r + q) % visibility_->samples(), queries);
    }
  }
  // Nothing to trace: no flux, or all of it cleared; but a spread screen
  // that found too few facing sources proves nothing (refine: the
  // children are screened again)
  if (spread && queries.size() < std::max<std::size_t>(
                    1, std::min<std::size_t>(targets.size(), static_cast<std::size_t>(receivers)) / 4)) {
    return FarClass::Partial;
  }
  if (queries.empty()) return FarClass::Visible;
  std::vector<std::uint8_t> hit(queries.size());
  scene_.occluded(queries, hit);
  counts.rays += static_cast<long long>(queries.size());
  const auto cut = std::count(hit.begin(), hit.end(), std::uint8_t{1});
  // Visible or hidden only where every receiver agrees
  if (cut == 0) return FarClass::Visible;
  // A spread screen saw some of the pairs only: never hidden
  if (cut < static_cast<long>(hit.size()) || spread || draws.cleared) return FarClass::Partial;
  // Nor where a pair has near-field terms: the polygon rule adds them
  // outside the lists, so dropping the block would leave them
  if (nearTerms_) {
    for (Index i : targets) {
      for (Index j : all) {
        if (i != j && (nearTerms_(i, j) || nearTerms_(j, i))) return FarClass::Partial;
      }
    }
  }
  return FarClass::Hidden;
}

double FarFieldClassifier::occludableFlux(Index i, std::span<const Index> sources,
                                          std::span<const double> weight) const {
  double total = 0.0;
  for (Index j : sources) {
    if (i != j && needsRays(audit_, patches_, i, j)) total += fluxWeight(patches_, i, j) * weight[static_cast<std::size_t>(j)];
  }
  return total / (std::numbers::pi * patches_.area(i));
}

void FarFieldClassifier::sampledOcclusion(Index i, std::span<const Index> sources,
                                          std::vector<std::pair<Index, double>>& out,
                                          FarClassCounts& counts, int draws) const {
  if (!visibility_) throw std::logic_error("sampledOcclusion needs the classifier's PairVisibility");
  Draws f;  // weights F_ij: the running sum's total is F
  fillDraws(patches_, audit_, i, sources, std::numbers::pi * patches_.area(i), f);
  if (f.sources.empty()) return;
  const double total = f.total();
  const int k = draws > 0 ? draws : visibility_->samples();
  std::vector<SegmentQuery> queries;
  std::vector<Index> drawn;
  queries.reserve(static_cast<std::size_t>(k));
  // Stratified and rotated (Cranley-Patterson) by a hash of the receiver
  // and the block's first source, so that the expected number of draws
  // of source j is k F_ij / F over the rotations, and each draw's segment
  // hashed apart from its stratum, so that a drawn source is tested with
  // any of its k segments: the estimate's mean over the hashes is the
  // per-pair rule's sum. Deterministic: the same block, the same draws
  const std::uint64_t block = mix(static_cast<std::uint64_t>(i) << 32 ^ static_cast<std::uint64_t>(sources.front()));
  const double shift = static_cast<double>(block >> 11) * 0x1.0p-53;
  for (int r = 0; r < k; ++r) {
    const Index j = f.at((r + shift) / k * total);
    const auto segment = static_cast<int>(mix(block + static_cast<std::uint64_t>(r) + 1) %
                                          static_cast<std::uint64_t>(visibility_->samples()));
    visibility_->appendQuery(i, j, segment, queries);
    drawn.push_back(j);
  }
  std::vector<std::uint8_t> hit(queries.size());
  scene_.occluded(queries, hit);
  counts.rays += static_cast<long long>(queries.size());
  for (int r = 0; r < k; ++r) {
    if (hit[static_cast<std::size_t>(r)]) out.emplace_back(drawn[static_cast<std::size_t>(r)], -total / k);
  }
}

}  // namespace radfmm
