#pragma once
// From radiosity (power per unit area, RGB) to display values in [0, 1].
// The seed showed radiosity clamped to [0, 1] as it is (linear); the scenes'
// emissions are scaled so that lit surfaces stay below 1 (scenes/*.json), so
// only emitters clip. Gamma 2.2 (display = clamp(R)^(1/2.2)) brightens the
// dim, indirectly lit parts the way an sRGB monitor expects.

#include <string>

#include "core/types.hpp"

namespace radfmm {

// The usual display gamma (sRGB is close to a 2.2 power law).
inline constexpr double kDisplayGamma = 2.2;

enum class ToneMap { LinearClamp, Gamma };

Vec3 toneMap(const Vec3& radiosity, ToneMap map);

const char* toneMapName(ToneMap map);  // "linear" | "gamma 2.2"

}  // namespace radfmm
