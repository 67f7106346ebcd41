#pragma once
// The contract every method implements (method.md, section 1): the gather
// y = F x, built once (setup, the constructor) and applied once per Jacobi
// iteration. The solver never knows which method it holds.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.hpp"

namespace radfmm {

// Wall time of one named stage of an apply (P2P, S2M, M2L, L2P, ...).
struct StageTime {
  std::string name;
  double seconds = 0.0;
};

class GatherOperator {
 public:
  virtual ~GatherOperator() = default;

  // The method's name as the CLI spells it ("direct", "slfmm", ...).
  virtual std::string name() const = 0;

  // y = F x, both #N by 3 (one column per colour channel). y is resized.
  virtual void apply(const RgbField& x, RgbField& y) = 0;

  // Stages of the last apply, in order; one entry for single-stage methods.
  virtual std::vector<StageTime> lastApplyStages() const = 0;

  // Bytes of data precomputed in setup (beyond the patch data itself).
  virtual std::size_t setupBytes() const = 0;

  // The method's resolved parameters (after defaults), for metrics.json.
  virtual nlohmann::json parameters() const = 0;
};

}  // namespace radfmm
