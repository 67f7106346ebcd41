// The rays of --visibility-grain block (methods/block_visibility_correction.hpp
// says what the grain computes with them), for one block at a time in
// place of k per patch pair (method.md, section 5):
//
//  - screenBlock screens the block of target group a's receivers
//    gathering group b: one segment per receiver, to a source drawn by
//    its F_ij. All free: visible; all cut: hidden; else partly visible.
//  - sampledOcclusion draws k sources of b for one receiver i with
//    probability F_ij / F (stratified inversion of the cumulative F_ij in
//    b's order, which is the tree's Morton order, so the draws spread over
//    b) and traces segment r of pair (i, j_r), one of the per-pair rule's
//    own segments; every cut draw becomes an entry -F / k at j_r.
//
// F_ij is the point rule on centroids (world frame, dimensionless);
// pairs of shapes the audit clears are not drawn (V = 1 there).
// Deterministic: the same block always gives the same draws.

#include <algorithm>
#include <cmath>
#include <numbers>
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

}  // namespace

FarClass FarFieldClassifier::screenBlock(int a, int b, FarClassCounts& counts) const {
  if (!visibility_) throw std::logic_error("screenBlock needs the classifier's PairVisibility");
  // One segment per receiver of a, to a source of b drawn by its F_ij
  // weight: a receiver that a shadow covers is seen (a flux-weighted draw
  // over the whole block missed the floor patches inside a block's
  // footprint: 0.14 of error on scene C, N = 5,048)
  std::vector<SegmentQuery> queries;
  std::vector<double> cumulative;
  std::vector<Index> sources;
  int r = 0;
  // Flux no ray may remove: of a shape pair the audit clears, or of a pair
  // with near-field terms (the polygon rule adds them outside the lists,
  // so dropping the block would leave them): such a block is never hidden
  bool kept = false;
  for (Index i : group(a)) {
    cumulative.clear();
    sources.clear();
    double total = 0.0;
    for (Index j : group(b)) {
      if (i == j) continue;
      if (nearTerms_ && (nearTerms_(i, j) || nearTerms_(j, i))) kept = true;
      const double w = fluxWeight(patches_, i, j);
      if (w <= 0.0) continue;
      if (!audit_.needs(patches_.shape[static_cast<std::size_t>(i)],
                        patches_.shape[static_cast<std::size_t>(j)])) {
        kept = true;
        continue;
      }
      total += w;
      cumulative.push_back(total);
      sources.push_back(j);
    }
    if (sources.empty()) continue;
    // A fixed low-discrepancy point per receiver (golden ratio steps)
    const double u = std::fmod(0.5 + 0.6180339887498949 * r, 1.0) * total;
    const auto at = std::lower_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin();
    const auto last = static_cast<std::ptrdiff_t>(sources.size()) - 1;
    visibility_->appendQuery(i, sources[static_cast<std::size_t>(std::min(at, last))],
                             r % visibility_->samples(), queries);
    ++r;
  }
  if (queries.empty()) return FarClass::Visible;  // nothing to trace: no flux, or all of it cleared
  std::vector<std::uint8_t> hit(queries.size());
  scene_.occluded(queries, hit);
  counts.rays += static_cast<long long>(queries.size());
  const auto cut = std::count(hit.begin(), hit.end(), std::uint8_t{1});
  // Visible or hidden only where every receiver agrees
  if (cut == 0) return FarClass::Visible;
  if (cut == static_cast<long>(hit.size()) && !kept) return FarClass::Hidden;
  return FarClass::Partial;
}

void FarFieldClassifier::sampledOcclusion(Index i, std::span<const Index> sources,
                                          std::vector<std::pair<Index, double>>& out,
                                          FarClassCounts& counts) const {
  if (!visibility_) throw std::logic_error("sampledOcclusion needs the classifier's PairVisibility");
  std::vector<double> cumulative;
  std::vector<Index> traced;
  double total = 0.0;  // sum of F_ij over the sources that need rays
  for (Index j : sources) {
    if (i == j || !audit_.needs(patches_.shape[static_cast<std::size_t>(i)],
                                patches_.shape[static_cast<std::size_t>(j)])) {
      continue;
    }
    const double f = fluxWeight(patches_, i, j) / (std::numbers::pi * patches_.area(i));
    if (f <= 0.0) continue;
    total += f;
    cumulative.push_back(total);
    traced.push_back(j);
  }
  if (traced.empty()) return;
  const int k = visibility_->samples();
  std::vector<SegmentQuery> queries;
  std::vector<Index> drawn;
  queries.reserve(static_cast<std::size_t>(k));
  const auto last = static_cast<std::ptrdiff_t>(traced.size()) - 1;
  for (int r = 0; r < k; ++r) {
    const double u = (r + 0.5) / k * total;
    const auto at = std::lower_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin();
    const Index j = traced[static_cast<std::size_t>(std::min(at, last))];
    visibility_->appendQuery(i, j, r, queries);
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
