#pragma once
// Random small triangles in the unit cube, with a fixed seed: synthetic
// patches for tests and benchmarks whose cost or invariants do not depend on
// a realistic scene.

#include <cstdint>

#include "scene/patches.hpp"

namespace radfmm {

// n triangles of size about `size` with centres uniform in [0, 1]^3 and
// random orientations; rho = 0.5, E = 0 unless a test sets them.
Patches randomPatches(Index n, std::uint64_t seed, double size = 0.01);

}  // namespace radfmm
