#include "methods/direct.hpp"

#include <omp.h>

#include <algorithm>
#include <stdexcept>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "kernel/p2p.hpp"
#include "kernel/form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/near_rule.hpp"

namespace radfmm {

// Sources are swept in blocks of kSourceBlock (kernel/p2p.hpp) that stay in
// L1/L2 while a tile of receivers reads them.
constexpr Index kReceiverTile = 64;

namespace {

template <typename Real>
class DirectOperator final : public GatherOperator {
 public:
  DirectOperator(const Patches& patches, RowRange rows, bool moments)
      : cloud_(makePointCloud<Real>(patches, kernelFrame(patches))),
        begin_(rows.begin),
        end_(rows.end < 0 ? patches.size() : rows.end) {
    if (begin_ < 0 || begin_ > end_ || end_ > patches.size()) {
      throw std::invalid_argument("DirectOperator: rows outside the patches");
    }
    if (moments) {
      // The moment term ramped by size (momentRamp), as C assumes
      const KernelFrame frame = kernelFrame(patches);
      setSecondMoments(cloud_, patches, frame);
      const Eigen::VectorXd sizes = triangleSizes(patches) / frame.scale;
      setMomentRamp(cloud_, std::span<const double>(sizes.data(), static_cast<size_t>(sizes.size())));
    }
  }

  std::string name() const override { return "direct"; }

  void apply(const RgbField& x, RgbField& y) override {
    Timer timer;
    const Index n = cloud_.size();
    // Fold A_j / pi into the source values once per apply.
    setWeights(cloud_, x, weights_);
    y.setZero(n, 3);
    // Only rows [begin_, end_) (all of them unless split over MPI ranks)
    const Index tiles = (end_ - begin_ + kReceiverTile - 1) / kReceiverTile;
#pragma omp parallel for schedule(dynamic, 4)
    for (Index t = 0; t < tiles; ++t) {
      const Index i0 = begin_ + t * kReceiverTile;
      const Index i1 = std::min(end_, i0 + kReceiverTile);
      for (Index j0 = 0; j0 < n; j0 += kSourceBlock) {
        const Index j1 = std::min(n, j0 + kSourceBlock);
        for (Index i = i0; i < i1; ++i) {
          Real part[3];
          p2pGather(cloud_.x[i], cloud_.y[i], cloud_.z[i], cloud_.nx[i], cloud_.ny[i],
                    cloud_.nz[i], cloud_, weights_, j0, j1, part);
          y(i, 0) += part[0];
          y(i, 1) += part[1];
          y(i, 2) += part[2];
        }
      }
    }
    stages_ = {{"P2P", timer.seconds()}};
  }

  std::vector<StageTime> lastApplyStages() const override { return stages_; }

  std::size_t setupBytes() const override {
    return cloud_.bytes() + 3 * static_cast<std::size_t>(cloud_.size()) * sizeof(Real);
  }

  nlohmann::json parameters() const override {
    nlohmann::json j = {
        {"precision", precisionName(sizeof(Real) == 4 ? Precision::Float : Precision::Double)},
        {"source_block", kSourceBlock},
        {"receiver_tile", kReceiverTile},
        {"pair_rule", cloud_.hasMoments() ? "moment" : "point"}};
    if (begin_ > 0 || end_ < cloud_.size()) j["rows"] = {begin_, end_};
    return j;
  }

 private:
  PointCloud<Real> cloud_;
  Index begin_, end_;
  SourceWeights<Real> weights_;
  std::vector<StageTime> stages_;
};

// The quadrature band's correction (quadrature - point over the pairs
// closer than rule.reach of the source; minus the moment rule with
// rule.momentFar) at `rows`, scalar and in double: the
// reference for methods/near_band's vectorised traversal, with the band's
// membership decided in the same kernel-frame arithmetic.
RgbField bandRows(const Patches& patches, const std::vector<Index>& rows, const RgbField& x,
                  const NearRule& rule) {
  const KernelFrame frame = kernelFrame(patches);
  const double inv = 1.0 / frame.scale;
  const Eigen::VectorXd size = triangleSizes(patches) * inv;
  const auto at = [&](Index i, int d) { return (patches.centre(i, d) - frame.origin[d]) * inv; };
  RgbField y = RgbField::Zero(static_cast<Index>(rows.size()), 3);
  const auto count = static_cast<Index>(rows.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (Index k = 0; k < count; ++k) {
    const Index i = rows[static_cast<size_t>(k)];
    const double ci[3] = {at(i, 0), at(i, 1), at(i, 2)};
    const double ni[3] = {patches.normal(i, 0), patches.normal(i, 1), patches.normal(i, 2)};
    for (Index j = 0; j < patches.size(); ++j) {
      const double cj[3] = {at(j, 0), at(j, 1), at(j, 2)};
      const double dx = cj[0] - ci[0], dy = cj[1] - ci[1], dz = cj[2] - ci[2];
      const double reach = rule.reach(size(j));
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (!(r2 < reach * reach)) continue;
      const double nj[3] = {patches.normal(j, 0), patches.normal(j, 1), patches.normal(j, 2)};
      double v[9];
      for (int m = 0; m < 9; ++m) v[m] = (patches.vertices(j, m) - frame.origin[m % 3]) * inv;
      const double area = patches.area(j) * inv * inv;
      const double base = rule.momentFar ? momentFormFactor(ci, ni, v, nj, area)
                                         : pointFormFactor(ci, ni, cj, nj, area);
      const double g = rule.band(ci, ni, v, nj, area, size(j), r2) - base;
      y.row(k) += g * x.row(j);
    }
  }
  return y;
}

}  // namespace

Precision parsePrecision(const std::string& name) {
  if (name == "float") return Precision::Float;
  if (name == "double") return Precision::Double;
  throw InputError("--precision: '" + name + "' is not one of float, double");
}

const char* precisionName(Precision p) { return p == Precision::Float ? "float" : "double"; }

RgbField directGatherRows(const Patches& patches, const std::vector<Index>& rows,
                          const RgbField& x, const FormFactorOptions& formFactor) {
  checkFarRule(formFactor);
  const KernelFrame frame = kernelFrame(patches);
  PointCloud<double> cloud = makePointCloud<double>(patches, frame);
  if (formFactor.rule == FormFactorRule::Polygon && momentBase(formFactor)) setSecondMoments(cloud, patches, frame);
  SourceWeights<double> w;
  setWeights(cloud, x, w);
  RgbField y(static_cast<Index>(rows.size()), 3);
  const auto count = static_cast<Index>(rows.size());
#pragma omp parallel for schedule(dynamic, 16)
  for (Index k = 0; k < count; ++k) {
    const auto i = static_cast<size_t>(rows[static_cast<size_t>(k)]);
    double part[3];
    p2pGather(cloud.x[i], cloud.y[i], cloud.z[i], cloud.nx[i], cloud.ny[i], cloud.nz[i], cloud, w,
              0, cloud.size(), part);
    y.row(k) << part[0], part[1], part[2];
  }
  if (formFactor.rule == FormFactorRule::Polygon && !rows.empty()) {
    const NearRadii radii = nearRadii(formFactor);
    const bool withBand = radii.band > radii.exact;
    y += makeNearFieldCorrection(patches, radii.exact, rows,
                                 withBand ? NearBase::Quadrature : NearBase::Point)
             .c *
         x;
    if (withBand) {
      y += bandRows(patches, rows, x, NearRule(formFactor));
    }
  }
  return y;
}

std::unique_ptr<GatherOperator> makeDirectOperator(const Patches& patches, Precision precision,
                                                   RowRange rows, bool moments) {
  if (precision == Precision::Float) return std::make_unique<DirectOperator<float>>(patches, rows, moments);
  return std::make_unique<DirectOperator<double>>(patches, rows, moments);
}

}  // namespace radfmm
