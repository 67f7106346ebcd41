#pragma once
// Jacobi iteration for (I - D F) R = E, Eq. (6) of method.md:
//   R^(k+1) = E + D (F R^(k)),  R^(0) = E.
// Either a fixed number of iterations (the seed's timing runs used 3) or a
// relative tolerance on the update size |R^(k+1) - R^(k)| / |R^(k+1)|
// (Frobenius norm over all patches and channels), with a cap.

#include <functional>
#include <vector>

#include "methods/gather_operator.hpp"
#include "scene/patches.hpp"

namespace radfmm {

struct JacobiOptions {
  int iterations = 0;        // > 0: exactly this many steps, no tolerance
  double tolerance = 0.0;    // > 0 (with iterations == 0): stop when the update size <= this
  int maxIterations = 10000; // the cap in tolerance mode
};

struct IterationRecord {
  double updateSize = 0.0;    // |R^(k+1) - R^(k)| / |R^(k+1)|
  double applySeconds = 0.0;  // wall time of this iteration's F x
  std::vector<StageTime> stages;
};

struct JacobiResult {
  RgbField radiosity;  // #N by 3
  std::vector<IterationRecord> iterations;
  bool converged = false;  // tolerance mode: reached; fixed mode: always false
};

using IterationCallback = std::function<void(int iteration, const IterationRecord&)>;

// Throws SolveError when R becomes non-finite, when the update size has grown
// for kDivergenceWindow consecutive steps (the spectral radius of D F exceeds
// 1; the message estimates it), and in tolerance mode when the cap is reached.
JacobiResult solveJacobi(GatherOperator& gather, const Patches& patches,
                         const JacobiOptions& options, const IterationCallback& onIteration = {});

}  // namespace radfmm
