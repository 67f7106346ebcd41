#include "methods/near_field_correction.hpp"

#include <fmt/format.h>

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "boxes/box_grid.hpp"
#include "core/error.hpp"
#include "core/physical_memory.hpp"
#include "methods/far_field_occlusion.hpp"
#include "core/timer.hpp"
#include "kernel/form_factor.hpp"
#include "kernel/polygon_form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/band_model.hpp"
#include "methods/near_band.hpp"

namespace radfmm {

namespace {

// Search grid cells per axis at most: 128^3 cells of 4 bytes.
constexpr int kMaxSearchCells = 128;
// Peak bytes per candidate pair while C is built: the per-row (index,
// value) lists (16) and the final compressed matrix (12) coexist.
constexpr double kBytesPerPair = 28;
// Peak bytes per receiver row: a std::vector header and the CSR offset.
constexpr double kBytesPerRow = 32;
// |C_ij| at or below this is not stored. Form factors are dimensionless, so
// the bound is absolute: a row of N <= 1e8 dropped entries moves a row sum by
// at most 1e-7, and in practice the dropped entries are exact zeros or
// rounding (1e-30) of coplanar pairs.
constexpr double kNegligibleCorrection = 1e-15;

// The pairs (i, j) with |c_i - c_j| < threshold * size_j, j != i, found in
// the neighbourhoods of a grid whose boxes are at least threshold * max size
// wide (so that every near pair is in neighbouring boxes). Each box's
// patches (id order) are cut into runs of one shape, so that a caller can
// skip a whole run whose shape cannot face the receiver's without testing
// its patches: on scene A every near candidate is a sphere's own (41.7
// million at N = 1e6; skipping them by runs took its near-field setup from
// 1.26 to 0.43 s, session 18).
class NearPairSearch {
 public:
  NearPairSearch(const Patches& patches, double threshold)
      : patches_(patches), sizes_(triangleSizes(patches)), threshold_(threshold) {
    const Index n = patches.size();
    const double reach = threshold * (n > 0 ? sizes_.maxCoeff() : 0.0);
    const double side =
        n > 0 ? (patches.centre.colwise().maxCoeff() - patches.centre.colwise().minCoeff())
                    .maxCoeff()
              : 0.0;
    int k = 1;
    if (std::isfinite(reach) && reach > 0.0 && side > reach) {
      k = static_cast<int>(std::min<double>(kMaxSearchCells, std::floor(side / reach)));
    }
    grid_ = makeBoxGrid(patches.centre, std::max(k, 1));
    const std::vector<int>& shape = patches.shape;
    const auto runShape = [&](Index id) {
      return shape.empty() ? kSeveralShapes : shape[static_cast<size_t>(id)];
    };
    for (size_t b = 0; b + 1 < grid_.begin.size(); ++b) {
      boxRuns_.push_back(static_cast<Index>(runs_.size()));
      for (Index s = grid_.begin[b]; s < grid_.begin[b + 1]; ++s) {
        const int sj = runShape(grid_.order[static_cast<size_t>(s)]);
        if (s == grid_.begin[b] || runs_.back().shape != sj) runs_.push_back({sj, s, s});
        runs_.back().end = s + 1;
      }
    }
    boxRuns_.push_back(static_cast<Index>(runs_.size()));
  }

  // Calls visit(j) for each near source j of receiver i, in the runs whose
  // shape keep(shape) accepts; returns how many sources the refused runs of
  // i's neighbouring boxes hold (not tested for nearness).
  template <typename Keep, typename Visit>
  Index forEachNear(Index i, Keep&& keep, Visit&& visit) const {
    const Vec3 ci = patches_.centre.row(i).transpose();
    const int box = grid_.boxOfPatch[static_cast<size_t>(i)];
    Index skipped = 0;
    for (int nb : grid_.near[static_cast<size_t>(box)]) {
      for (Index run = boxRuns_[static_cast<size_t>(nb)];
           run < boxRuns_[static_cast<size_t>(nb) + 1]; ++run) {
        const Run& r = runs_[static_cast<size_t>(run)];
        if (!keep(r.shape)) {
          skipped += r.end - r.begin;
          continue;
        }
        for (Index s = r.begin; s < r.end; ++s) {
          const Index j = grid_.order[static_cast<size_t>(s)];
          if (j == i) continue;
          const double reach = threshold_ * sizes_(j);
          if ((patches_.centre.row(j).transpose() - ci).squaredNorm() < reach * reach) visit(j);
        }
      }
    }
    return skipped;
  }

 private:
  struct Run {
    int shape;
    Index begin, end;  // into grid_.order
  };
  const Patches& patches_;
  Eigen::VectorXd sizes_;
  double threshold_;
  BoxGrid grid_;
  std::vector<Run> runs_;       // by box, then order
  std::vector<Index> boxRuns_;  // #boxes + 1: box b's runs are runs_[boxRuns_[b], boxRuns_[b + 1])
};

// Patch i's centre, normal and triangle in the kernel frame (the frame the
// point-rule loops use, so that C cancels their near pairs to rounding).
struct FramePatch {
  double c[3], n[3], v[9], area;
};

FramePatch framePatch(const Patches& p, const KernelFrame& frame, Index i) {
  FramePatch f{};
  const double inv = 1.0 / frame.scale;
  for (int d = 0; d < 3; ++d) {
    f.c[d] = (p.centre(i, d) - frame.origin[d]) * inv;
    f.n[d] = p.normal(i, d);
    for (int k = 0; k < 3; ++k) f.v[3 * k + d] = (p.vertices(i, 3 * k + d) - frame.origin[d]) * inv;
  }
  f.area = p.area(i) * inv * inv;
  return f;
}

// Progress of a long setup on stderr (issue 14, part 7: `--polygon-threshold
// inf` at N = 20,000 was silent for over a minute): nothing for the first
// kQuietSeconds, then a line every kProgressSeconds with an estimate.
constexpr double kQuietSeconds = 3.0;
constexpr double kProgressSeconds = 5.0;

class SetupProgress {
 public:
  explicit SetupProgress(Index total) : total_(total) {}
  // Called by every thread after each row; only thread 0 reports.
  void rowDone() {
    const Index done = ++done_;
    if (omp_get_thread_num() != 0 || (done & 63) != 0) return;
    const double t = timer_.seconds();
    if (t < kQuietSeconds || t < next_) return;
    next_ = t + kProgressSeconds;
    const double fraction = static_cast<double>(done) / static_cast<double>(total_);
    std::fprintf(stderr, "near field: %.0f%% of %lld receivers after %.0f s, about %.0f s left\n",
                 100 * fraction, static_cast<long long>(total_), t, t * (1 - fraction) / fraction);
  }

 private:
  Index total_;
  std::atomic<Index> done_{0};
  Timer timer_;
  double next_ = 0.0;
};

class ExactNearFieldOperator final : public GatherOperator, public OperatorWrapper {
 public:
  // C's row r is receiver firstRow + r (C holds a contiguous share of rows).
  ExactNearFieldOperator(std::unique_ptr<GatherOperator> inner, NearFieldCorrection correction,
                         std::unique_ptr<NearBand> band, FormFactorOptions options,
                         Index firstRow = 0, bool carriedBand = false)
      : inner_(std::move(inner)),
        correction_(std::move(correction)),
        band_(std::move(band)),
        options_(options),
        firstRow_(firstRow),
        carriedBand_(carriedBand) {}

  std::string name() const override { return inner_->name(); }

  void apply(const RgbField& x, RgbField& y) override {
    inner_->apply(x, y);
    Timer timer;
    addCorrection(x, y);
    stages_ = inner_->lastApplyStages();
    stages_.push_back({"near-exact", timer.seconds()});
    if (band_) {
      timer.restart();
      band_->addTo(x, y);
      stages_.push_back({"near-band", timer.seconds()});
    }
  }

  std::vector<StageTime> lastApplyStages() const override { return stages_; }

  GatherOperator& wrapped() override { return *inner_; }

  std::size_t setupBytes() const override {
    return inner_->setupBytes() + correction_.bytes() + (band_ ? band_->bytes() : 0);
  }

  // y += C x, rows in parallel on the apply's OpenMP team (Eigen's
  // product took 0.4-19 ms for 148,153 entries on scene B at N = 20,000,
  // depending on the machine's load, against about 1 ms for this loop).
  void addCorrection(const RgbField& x, RgbField& y) const {
    const auto& c = correction_.c;
    const int* outer = c.outerIndexPtr();
    const int* inner = c.innerIndexPtr();
    const double* value = c.valuePtr();
    const auto rows = static_cast<Index>(c.outerSize());
#pragma omp parallel for schedule(dynamic, 256)
    for (Index i = 0; i < rows; ++i) {
      double r = 0, g = 0, b = 0;
      for (int k = outer[i]; k < outer[i + 1]; ++k) {
        const Index j = inner[k];
        r += value[k] * x(j, 0);
        g += value[k] * x(j, 1);
        b += value[k] * x(j, 2);
      }
      y(firstRow_ + i, 0) += r;
      y(firstRow_ + i, 1) += g;
      y(firstRow_ + i, 2) += b;
    }
  }

  nlohmann::json parameters() const override {
    nlohmann::json p = inner_->parameters();
    p["form_factor"] = formFactorRuleName(FormFactorRule::Polygon);
    if (options_.threshold > 0.0) {
      p["polygon_threshold"] = correction_.threshold;
    } else {
      const NearRadii radii = nearRadii(options_);
      p["near_tol"] = options_.nearTol;
      p["near_exact_radius"] = radii.exact;
      // The band's outer radius for the largest sources (it grows for
      // smaller ones); with the moment far rule, or the band carried by the
      // inner operator (methods/band_model.hpp), it ends at the moment radius
      // (there C holds the band, precomputed: near_band_pairs 0)
      const bool momentBand = momentBase(options_) || carriedBand_;
      p["near_band_radius"] = momentBand ? nearMomentRadius(options_) : radii.band;
      p["near_band_in_c"] = momentBand;
      p["far_rule"] = farRuleName(options_.farRule);
      if (!momentBase(options_)) p["band_model"] = bandModelName(carriedBand_ ? BandModel::Carry : BandModel::Sum);
      p["near_band_pairs"] = band_ ? band_->pairs() : 0;
      p["near_band_candidates_zero_by_shape"] = band_ ? band_->candidatesZeroByShape() : 0;
      p["near_band_bytes"] = band_ ? band_->bytes() : 0;
      p["near_band_setup_seconds"] = band_ ? band_->setupSeconds() : 0.0;
    }
    p["near_pairs"] = correction_.candidatePairs;
    p["near_candidates_zero_by_shape"] = correction_.zeroByShapeCandidates;
    p["near_exact_pairs"] = correction_.pairs();
    p["near_exact_bytes"] = correction_.bytes();
    p["near_exact_setup_seconds"] = correction_.setupSeconds;
    return p;
  }

 private:
  std::unique_ptr<GatherOperator> inner_;
  NearFieldCorrection correction_;
  std::unique_ptr<NearBand> band_;
  FormFactorOptions options_;
  Index firstRow_;
  bool carriedBand_;  // the inner operator carries the band (band_model.hpp)
  std::vector<StageTime> stages_;
};

}  // namespace

std::size_t NearFieldCorrection::bytes() const {
  return static_cast<std::size_t>(c.nonZeros()) * (sizeof(double) + sizeof(int)) +
         static_cast<std::size_t>(c.outerSize() + 1) * sizeof(int);
}

Eigen::VectorXd triangleSizes(const Patches& patches) {
  Eigen::VectorXd size(patches.size());
  for (Index i = 0; i < patches.size(); ++i) {
    const auto v = patches.vertices.row(i);
    const double e0 = (v.segment<3>(3) - v.segment<3>(0)).squaredNorm();
    const double e1 = (v.segment<3>(6) - v.segment<3>(3)).squaredNorm();
    const double e2 = (v.segment<3>(0) - v.segment<3>(6)).squaredNorm();
    size(i) = std::sqrt(std::max({e0, e1, e2}));
  }
  return size;
}

NearFieldCorrection makeNearFieldCorrection(const Patches& patches, double threshold,
                                            const std::vector<Index>& rows, NearBase base,
                                            const ShapeFacing* facing, const NearRule* rule) {
  if (base == NearBase::Moment && !rule) throw std::invalid_argument("makeNearFieldCorrection: the moment base needs its rule");
  if (!(threshold > 0.0)) {
    throw InputError(fmt::format("--polygon-threshold must be > 0 (got {})", threshold));
  }
  Timer timer;
  std::vector<Index> receivers = rows;
  if (receivers.empty()) {
    receivers.resize(static_cast<size_t>(patches.size()));
    std::iota(receivers.begin(), receivers.end(), Index{0});
  }
  const auto count = static_cast<Index>(receivers.size());
  // Every pair: refuse before the O(N^2) count when it cannot be stored
  if (std::isinf(threshold)) {
    const double all = static_cast<double>(count) * static_cast<double>(patches.size() - 1);
    if (all > static_cast<double>(std::numeric_limits<int>::max()) ||
        all * kBytesPerPair > 0.5 * physicalMemoryBytes()) {
      throw InputError(fmt::format(
          "--polygon-threshold inf: every pair exact needs {:.3g} pairs at N = {}; too many "
          "(at most 2^31, and half the memory); give a finite threshold",
          all, patches.size()));
    }
  }
  const NearPairSearch search(patches, threshold);
  // Runs of a shape that cannot face the receiver's are skipped whole: both
  // rules are 0 there (a sphere's own neighbours, a wall's own)
  const bool byShape = facing && facing->shapes > 0;
  // keep(shape) of forEachNear for receiver i: the runs whose shape may face i's
  const auto mayFace = [&](Index i) {
    const int si = byShape ? patches.shape[static_cast<size_t>(i)] : kSeveralShapes;
    return [&facing, si](int sj) { return !facing || !facing->cannotFace(si, sj); };
  };

  // Count the pairs first: refuse before allocating what cannot fit
  std::vector<Index> rowPairs(static_cast<size_t>(count) + 1, 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (Index r = 0; r < count; ++r) {
    const Index i = receivers[static_cast<size_t>(r)];
    Index m = 0;
    search.forEachNear(i, mayFace(i), [&](Index) { ++m; });
    rowPairs[static_cast<size_t>(r) + 1] = m;
  }
  std::partial_sum(rowPairs.begin(), rowPairs.end(), rowPairs.begin());
  const double needed =
      static_cast<double>(rowPairs.back()) * kBytesPerPair + static_cast<double>(count) * kBytesPerRow;
  if (needed > 0.5 * physicalMemoryBytes() ||
      rowPairs.back() > std::numeric_limits<int>::max()) {
    // An upper bound: every candidate counted, though pairs where the rules
    // agree (coplanar pairs of shapes that may face) are not stored
    if (base == NearBase::Moment) {
      throw InputError(fmt::format(
          "--near-tol: {} near pairs inside the moment radius ({:.3g} sizes) could need {:.1f} GiB, "
          "more than half the memory ({:.1f} GiB); raise --near-tol",
          rowPairs.back(), threshold, needed / (1 << 30), physicalMemoryBytes() / (1 << 30)));
    }
    throw InputError(fmt::format(
        "--polygon-threshold {}: {} near pairs would need {:.1f} GiB, more than half the memory "
        "({:.1f} GiB); lower the threshold",
        threshold, rowPairs.back(), needed / (1 << 30), physicalMemoryBytes() / (1 << 30)));
  }

  // C_ij = exact - point rule, row by row (rows are independent). Pairs
  // where both rules agree to kNegligibleCorrection are not stored. With a
  // ShapeFacing the coplanar pairs of a flat wall and the back-to-back pairs
  // of a convex surface (both rules 0 there, most near pairs of scenes A and
  // B) are skipped by their shapes before any rule; the threshold catches
  // the rest (such pairs without a ShapeFacing, and rounding).
  // Every patch in the kernel frame once, not once per pair
  const KernelFrame frame = kernelFrame(patches);
  std::vector<FramePatch> inFrame(static_cast<size_t>(patches.size()));
#pragma omp parallel for schedule(static)
  for (Index j = 0; j < patches.size(); ++j) inFrame[static_cast<size_t>(j)] = framePatch(patches, frame, j);
  // The moment base's sizes: world (the exact side, as the search decides) and kernel frame (the band's rules)
  const Eigen::VectorXd sizes = base == NearBase::Moment ? triangleSizes(patches) : Eigen::VectorXd();
  std::vector<std::vector<std::pair<int, double>>> entries(static_cast<size_t>(count));
  SetupProgress progress(count);
  Index zeroByShape = 0;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : zeroByShape)
  for (Index r = 0; r < count; ++r) {
    const Index i = receivers[static_cast<size_t>(r)];
    const FramePatch& pi = inFrame[static_cast<size_t>(i)];
    auto& row = entries[static_cast<size_t>(r)];
    zeroByShape += search.forEachNear(i, mayFace(i), [&](Index j) {
      const FramePatch& pj = inFrame[static_cast<size_t>(j)];
      double value = 0.0;
      if (base == NearBase::Moment) {
        // The rule inside the moment radius minus the moment rule
        const double reach = rule->radii.exact * sizes(j), size = sizes(j) / frame.scale;
        const bool exactPair = (patches.centre.row(j) - patches.centre.row(i)).squaredNorm() < reach * reach;
        double r2 = 0.0;
        for (int d = 0; d < 3; ++d) r2 += (pj.c[d] - pi.c[d]) * (pj.c[d] - pi.c[d]);
        const double f = exactPair ? polygonFormFactor(pi.c, pi.n, pj.v)
                                   : rule->band(pi.c, pi.n, pj.v, pj.n, pj.area, size, r2);
        // The operator's base: Eq. (2) plus the ramped moment term (momentRamp)
        const double point = pointFormFactor(pi.c, pi.n, pj.c, pj.n, pj.area);
        const double ramp = momentRamp(r2 / (size * size));
        value = f - point - ramp * (momentFormFactor(pi.c, pi.n, pj.v, pj.n, pj.area) - point);
      } else {
        const double exact = polygonFormFactor(pi.c, pi.n, pj.v);
        const double point = base == NearBase::Point
                                 ? pointFormFactor(pi.c, pi.n, pj.c, pj.n, pj.area)
                                 : quadratureFormFactor(pi.c, pi.n, pj.v, pj.n, pj.area);
        value = exact - point;
      }
      if (std::abs(value) > kNegligibleCorrection) row.emplace_back(static_cast<int>(j), value);
    });
    std::sort(row.begin(), row.end());
    progress.rowDone();
  }

  // Assemble the compressed row-major matrix
  NearFieldCorrection out;
  out.threshold = threshold;
  out.candidatePairs = rowPairs.back();
  out.zeroByShapeCandidates = zeroByShape;
  out.c.resize(count, patches.size());
  Index stored = 0;
  for (const auto& row : entries) stored += static_cast<Index>(row.size());
  out.c.resizeNonZeros(stored);
  Index at = 0;
  for (Index r = 0; r < count; ++r) {
    out.c.outerIndexPtr()[r] = static_cast<int>(at);
    for (const auto& [j, value] : entries[static_cast<size_t>(r)]) {
      out.c.innerIndexPtr()[at] = j;
      out.c.valuePtr()[at] = value;
      ++at;
    }
  }
  out.c.outerIndexPtr()[count] = static_cast<int>(at);
  out.setupSeconds = timer.seconds();
  return out;
}

std::unique_ptr<GatherOperator> withExactNearField(std::unique_ptr<GatherOperator> inner,
                                                   NearFieldCorrection correction) {
  FormFactorOptions options;
  options.threshold = correction.threshold;
  return std::make_unique<ExactNearFieldOperator>(std::move(inner), std::move(correction), nullptr,
                                                  options);
}

std::unique_ptr<GatherOperator> withNearField(std::unique_ptr<GatherOperator> inner,
                                              const Patches& patches,
                                              const FormFactorOptions& options,
                                              Precision precision, RowRange rows,
                                              const ShapeFacing* given, bool carriedBand) {
  const NearRadii radii = nearRadii(options);
  const Index begin = rows.begin, end = rows.end < 0 ? patches.size() : rows.end;
  if (begin < 0 || begin > end || end > patches.size()) {
    throw std::invalid_argument("withNearField: rows outside the patches");
  }
  // With a band, C is exact - quadrature and the band covers every pair
  // closer than its outer radius: a pair is exact or quadrature whichever
  // side of the inner radius rounding puts it (C's search runs in world
  // coordinates, the band in the kernel frame and maybe float), never both
  // or neither. When the inner operator computes the moment rule for every
  // pair closer than the band's edge (FarRule::Moment, or mlfmm carrying
  // the band, band_model.hpp), what is left of the band ends at the moment
  // radius, a few pairs a patch: C holds it, precomputed (NearBase::Moment).
  const bool withBand = radii.band > radii.exact;
  const bool momentBand = withBand && (momentBase(options) || carriedBand);
  const NearBase base = momentBand ? NearBase::Moment : withBand ? NearBase::Quadrature : NearBase::Point;
  const NearRule rule(options);
  const double threshold = momentBand ? rule.mid : radii.exact;
  const ShapeFacing facing = given ? *given : shapeFacing(patches);
  NearFieldCorrection correction;
  if (begin == 0 && end == patches.size()) {
    correction = makeNearFieldCorrection(patches, threshold, {}, base, &facing, &rule);
  } else if (begin < end) {
    // The share's receivers only: C's setup is split like its rows
    std::vector<Index> share(static_cast<size_t>(end - begin));
    std::iota(share.begin(), share.end(), begin);
    correction = makeNearFieldCorrection(patches, threshold, share, base, &facing, &rule);
  } else {
    // No rows (more ranks than patches): an empty C ({} would mean all rows)
    correction.threshold = threshold;
    correction.c.resize(0, patches.size());
  }
  std::unique_ptr<NearBand> band;
  if (withBand && !momentBand) {
    band = makeNearBand(patches, 0.0, nearFineRadius(options), rule.mid, radii, precision, {begin, end},
                        &facing);
  }
  return std::make_unique<ExactNearFieldOperator>(std::move(inner), std::move(correction),
                                                  std::move(band), options, begin, withBand && carriedBand);
}

}  // namespace radfmm
