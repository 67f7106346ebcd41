#pragma once
// Builds the gather operator a run asks for, by method name. Setup (all
// work that does not depend on the radiosities) happens here.

#include <memory>
#include <string>
#include <vector>

#include "methods/box_methods.hpp"
#include "methods/direct.hpp"

namespace radfmm {

struct MethodOptions {
  std::string method = "direct";
  Precision precision = Precision::Float;
  BoxMethodOptions box;  // pre-fmm-s, pre-fmm-r, slfmm
};

// The method names the CLI accepts.
const std::vector<std::string>& methodNames();

// Throws InputError for an unknown method (listing the known ones).
std::unique_ptr<GatherOperator> makeOperator(const MethodOptions& options, const Patches& patches);

}  // namespace radfmm
