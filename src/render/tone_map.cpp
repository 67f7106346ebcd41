#include "render/tone_map.hpp"

#include <algorithm>
#include <cmath>

namespace radfmm {

Vec3 toneMap(const Vec3& radiosity, ToneMap map) {
  Vec3 d = radiosity.cwiseMax(0.0).cwiseMin(1.0);
  if (map == ToneMap::Gamma) {
    for (int c = 0; c < 3; ++c) d(c) = std::pow(d(c), 1.0 / kDisplayGamma);
  }
  return d;
}

const char* toneMapName(ToneMap map) { return map == ToneMap::Gamma ? "gamma 2.2" : "linear"; }

}  // namespace radfmm
