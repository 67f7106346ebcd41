#include "analysis/errors.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

namespace radfmm {

// Centres are written with 17 digits, so two files of the same scene agree
// to rounding; 1e-9 of the extent still tells a different mesh at once.
constexpr double kCentreRelativeTolerance = 1e-9;

namespace {

ErrorStats statsOf(const Eigen::ArrayXXd& diff, const Eigen::ArrayXXd& reference) {
  ErrorStats s;
  if (diff.size() == 0) return s;
  s.maxAbs = diff.abs().maxCoeff();
  s.meanAbs = diff.abs().mean();
  const double refNorm = std::sqrt(reference.square().sum());
  const double diffNorm = std::sqrt(diff.square().sum());
  s.relL2 = refNorm > 0.0 ? diffNorm / refNorm : (diffNorm > 0.0 ? INFINITY : 0.0);
  return s;
}

nlohmann::json statsJson(const ErrorStats& s) {
  return {{"max_abs", s.maxAbs}, {"mean_abs", s.meanAbs}, {"rel_l2", s.relL2}};
}

}  // namespace

ErrorReport compareRadiosity(const RgbField& result, const RgbField& reference) {
  if (result.rows() != reference.rows()) {
    throw InputError(fmt::format("cannot compare {} patches with {}", result.rows(),
                                 reference.rows()));
  }
  ErrorReport report;
  report.patches = result.rows();
  const Eigen::ArrayXXd diff = (result - reference).array();
  for (int c = 0; c < 3; ++c) {
    report.channel[static_cast<size_t>(c)] =
        statsOf(diff.col(c), reference.col(c).array());
  }
  report.all = statsOf(diff, reference.array());
  return report;
}

void checkSamePatches(const ResultTable& result, const ResultTable& reference,
                      const std::string& resultName, const std::string& referenceName) {
  const Index n = static_cast<Index>(result.id.size());
  if (n != static_cast<Index>(reference.id.size())) {
    throw InputError(fmt::format("{} has {} patches but {} has {}: not the same scene and N",
                                 resultName, n, referenceName, reference.id.size()));
  }
  const double extent =
      n > 0 ? (reference.centre.colwise().maxCoeff() - reference.centre.colwise().minCoeff())
                  .maxCoeff()
            : 0.0;
  const double tolerance = kCentreRelativeTolerance * std::max(extent, 1e-300);
  for (Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    if (result.id[k] != reference.id[k]) {
      throw InputError(fmt::format("row {}: id {} in {} but {} in {}", i + 1, result.id[k],
                                   resultName, reference.id[k], referenceName));
    }
    if ((result.centre.row(i) - reference.centre.row(i)).cwiseAbs().maxCoeff() > tolerance) {
      throw InputError(fmt::format("patch {}: centres differ between {} and {}: not the same mesh",
                                   result.id[k], resultName, referenceName));
    }
  }
}

ErrorReport compareResults(const ResultTable& result, const ResultTable& reference,
                           const std::string& resultName, const std::string& referenceName) {
  checkSamePatches(result, reference, resultName, referenceName);
  return compareRadiosity(result.radiosity, reference.radiosity);
}

nlohmann::json toJson(const ErrorReport& report) {
  return {{"patches", report.patches},
          {"r", statsJson(report.channel[0])},
          {"g", statsJson(report.channel[1])},
          {"b", statsJson(report.channel[2])},
          {"all", statsJson(report.all)}};
}

}  // namespace radfmm
