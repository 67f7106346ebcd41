#pragma once
// The direct method (method.md, section 4): y = F x by Eq. (2) over all
// pairs, O(N^2). The baseline every speed-up is quoted against, so it is
// blocked for cache, vectorised and threaded.

#include <memory>

#include "methods/form_factor_rule.hpp"
#include "methods/gather_operator.hpp"
#include "scene/patches.hpp"

namespace radfmm {

enum class Precision { Float, Double };

Precision parsePrecision(const std::string& name);  // "float" | "double"
const char* precisionName(Precision p);

// Receiver rows [begin, end) of a gather; end < 0: to the last patch.
struct RowRange {
  Index begin = 0, end = -1;
};

// rows: the receivers this operator computes (y is zero elsewhere): all of
// them, or one MPI rank's share (parallel/distributed_rows.hpp). moments:
// every pair takes the moment rule instead of Eq. (2) (FarRule::Moment's
// base; the near field corrects it inside the moment radius).
std::unique_ptr<GatherOperator> makeDirectOperator(const Patches& patches, Precision precision,
                                                   RowRange rows = {}, bool moments = false);

// (F x) at the patches `rows` only, by the direct sum in double: the exact
// reference for one apply of a fast method on sampled receivers (as FMM
// libraries validate at N too large for a full direct solve), with the
// given form factor. #rows by 3. Composed apart from the operators: under
// the moment base its cloud is not ramped (kernel/triangle_quadrature's
// momentRamp) and its band rows remove the moment term again, in double, so
// at extreme stacking (gaps orders of magnitude below the triangles' size)
// it, not the operator, would lose precision first.
RgbField directGatherRows(const Patches& patches, const std::vector<Index>& rows,
                          const RgbField& x, const FormFactorOptions& formFactor);

}  // namespace radfmm
