#include "analysis/sampled_error.hpp"

#include <algorithm>
#include <numeric>
#include <random>

#include "methods/direct.hpp"

namespace radfmm {

ErrorReport sampledApplyError(GatherOperator& op, const Patches& patches, const RgbField& x,
                              long count, const FormFactorOptions& formFactor,
                              const ReferenceCorrection& correction) {
  std::vector<Index> all(static_cast<size_t>(patches.size()));
  std::iota(all.begin(), all.end(), Index{0});
  std::vector<Index> rows;
  std::sample(all.begin(), all.end(), std::back_inserter(rows), count,
              std::mt19937_64(kSampleSeed));
  RgbField y;
  op.apply(x, y);
  RgbField sampled(static_cast<Index>(rows.size()), 3);
  for (size_t k = 0; k < rows.size(); ++k) sampled.row(static_cast<Index>(k)) = y.row(rows[k]);
  RgbField reference = directGatherRows(patches, rows, x, formFactor);
  if (correction) reference += correction(rows, x);
  return compareRadiosity(sampled, reference);
}

}  // namespace radfmm
