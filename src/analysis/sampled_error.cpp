#include "analysis/sampled_error.hpp"

#include <algorithm>
#include <numeric>
#include <random>

#include "methods/direct.hpp"
#include "parallel/mpi_session.hpp"

namespace radfmm {

ErrorReport sampledApplyError(GatherOperator& op, const Patches& patches, const RgbField& x,
                              long count, const FormFactorOptions& formFactor,
                              const ReferenceCorrection& correction, bool overRanks) {
  return sampledApplyErrors(op, patches, x, count, {&formFactor, 1}, correction, overRanks).front();
}

std::vector<ErrorReport> sampledApplyErrors(GatherOperator& op, const Patches& patches, const RgbField& x,
                                            long count, std::span<const FormFactorOptions> formFactors,
                                            const ReferenceCorrection& correction, bool overRanks) {
  std::vector<Index> all(static_cast<size_t>(patches.size()));
  std::iota(all.begin(), all.end(), Index{0});
  std::vector<Index> rows;
  std::sample(all.begin(), all.end(), std::back_inserter(rows), count,
              std::mt19937_64(kSampleSeed));
  RgbField y;
  op.apply(x, y);
  RgbField sampled(static_cast<Index>(rows.size()), 3);
  for (size_t k = 0; k < rows.size(); ++k) sampled.row(static_cast<Index>(k)) = y.row(rows[k]);
  // The reference at this rank's share of the sample (all of it in one process)
  const int ranks = overRanks ? mpiSize() : 1;
  const auto me = static_cast<size_t>(overRanks ? mpiRank() : 0);
  const std::vector<Index> starts = rowStarts(static_cast<Index>(rows.size()), ranks);
  const auto first = static_cast<size_t>(starts[me]), last = static_cast<size_t>(starts[me + 1]);
  const std::vector<Index> mine(rows.begin() + static_cast<std::ptrdiff_t>(first),
                                rows.begin() + static_cast<std::ptrdiff_t>(last));
  std::vector<ErrorReport> reports;
  for (const FormFactorOptions& formFactor : formFactors) {
    RgbField reference = RgbField::Zero(static_cast<Index>(rows.size()), 3);
    if (!mine.empty()) {
      RgbField part = directGatherRows(patches, mine, x, formFactor);
      if (correction) part += correction(mine, x);
      reference.middleRows(static_cast<Index>(first), static_cast<Index>(mine.size())) = part;
    }
    if (ranks > 1) allgatherRows(reference, starts);
    reports.push_back(compareRadiosity(sampled, reference));
  }
  return reports;
}

}  // namespace radfmm
