#pragma once
// The error of one apply y = F x of a fast method on a fixed random sample
// of receivers, against the exact direct sum at those receivers: how FMM
// libraries validate at N too large for a full direct solve (method.md,
// section 6).

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "analysis/errors.hpp"
#include "methods/form_factor_rule.hpp"
#include "methods/gather_operator.hpp"
#include "scene/patches.hpp"

namespace radfmm {

// Fixed seed, so that every method and commit samples the same patches.
inline constexpr std::uint64_t kSampleSeed = 20261212;

// Rows of a correction the reference adds to the direct sum at the given
// receivers (visibility's C x: methods/visibility_correction.hpp).
using ReferenceCorrection = std::function<RgbField(const std::vector<Index>& rows, const RgbField& x)>;

// `count` distinct receivers drawn with kSampleSeed (all when count >= N);
// the direct sum uses `formFactor`, the form factor `op` was built with,
// plus `correction` when given (direct with the run's visibility).
// overRanks: every MPI rank calls this together (solve under mpirun, op
// split over them): each computes the reference at its share of the
// sampled receivers and the shares are exchanged, so the report is the
// one process's, to the bit (each receiver's sum is the same code). Not
// under `run --shard`, whose ranks run different configurations.
ErrorReport sampledApplyError(GatherOperator& op, const Patches& patches, const RgbField& x,
                              long count, const FormFactorOptions& formFactor,
                              const ReferenceCorrection& correction = {}, bool overRanks = false);

// The same apply against several references, one report per form factor
// (mlfmm carrying the band: against its rule, and against the moment rule
// it carries, methods/band_model.hpp).
std::vector<ErrorReport> sampledApplyErrors(GatherOperator& op, const Patches& patches, const RgbField& x,
                                            long count, std::span<const FormFactorOptions> formFactors,
                                            const ReferenceCorrection& correction = {},
                                            bool overRanks = false);

}  // namespace radfmm
