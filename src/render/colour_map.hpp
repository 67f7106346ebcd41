#pragma once
// viridis (van der Walt and Smith, matplotlib 1.5, 2015): a perceptually
// uniform colour map, dark blue-violet at 0 through teal to yellow at 1,
// ordered in lightness (so it reads in grey print) and readable with the
// common colour-vision deficiencies. Used for per-patch error maps.

#include "core/types.hpp"

namespace radfmm {

// t in [0, 1] (clamped) to a display colour. 33 evenly spaced entries of matplotlib's
// 256-entry table, linearly interpolated: within 1.7/255 of
// the full table in every channel.
Vec3 viridis(double t);

}  // namespace radfmm
