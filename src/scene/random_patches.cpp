#include "scene/random_patches.hpp"

#include <random>

namespace radfmm {

Patches randomPatches(Index n, std::uint64_t seed, double size) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Matrix<double, Eigen::Dynamic, 9> v(n, 9);
  for (Index i = 0; i < n; ++i) {
    const Vec3 c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) {
      v.row(i).segment<3>(3 * k) =
          (c + size * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)).transpose();
    }
  }
  return makePatches(v, RgbField::Constant(n, 3, 0.5), RgbField::Zero(n, 3),
                     std::vector<int>(static_cast<size_t>(n), 0), {"random"});
}

}  // namespace radfmm
