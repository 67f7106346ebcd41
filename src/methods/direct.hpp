#pragma once
// The direct method (method.md, section 4): y = F x by Eq. (2) over all
// pairs, O(N^2). The baseline every speed-up is quoted against, so it is
// blocked for cache, vectorised and threaded.

#include <memory>

#include "methods/gather_operator.hpp"
#include "scene/patches.hpp"

namespace radfmm {

enum class Precision { Float, Double };

Precision parsePrecision(const std::string& name);  // "float" | "double"
const char* precisionName(Precision p);

std::unique_ptr<GatherOperator> makeDirectOperator(const Patches& patches, Precision precision);

}  // namespace radfmm
