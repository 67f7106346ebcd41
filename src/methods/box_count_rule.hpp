#pragma once
// The default K of each box method: the K that minimises a count of the
// kernel evaluations of one apply, computed on the actual box grid of the
// scene (not on a uniform-density formula), so that it follows the scene's
// shape. Matrix products of the fits (a few flops each against ~20 for a
// kernel evaluation) and setup are not counted.
//
//   near  = sum_b n_b * sum_{c near b} n_c
//   pre-fmm-s: near + sum_b n_b * sum_{c far b} p_c
//   pre-fmm-r: near + sum_b m_b * sum_{c far b} n_c + sum_{b fitted} n_b * P
//   slfmm:     near + sum_b m_b * sum_{c far b} p_c + sum_{b fitted} n_b * P
//
// with n_b the patches of box b, p_c = min(P, n_c) its S-proxies, m_b its
// R-check triangles (min(M, n_b) for the subset strategy, else M). At
// K = 1 every pair is near and no box is fitted: N^2, the direct sum, which
// is what the method then runs (no expansions are built); so K = 1 is the
// rule's answer wherever it predicts that every K > 1 loses to the direct sum.

#include "boxes/box_grid.hpp"
#include "methods/box_methods.hpp"

namespace radfmm {

// Kernel evaluations of one apply for grid `grid`.
double applyCost(BoxMethod method, const BoxGrid& grid, const SurfaceOptions& surfaces);

struct BoxCountChoice {
  int k = 1;
  double cost = 0.0;  // modelled kernel evaluations per apply
};

// The K in 1..kMax minimising applyCost, for centres in the kernel frame.
BoxCountChoice chooseBoxCount(BoxMethod method, const Vec3Field& centres,
                              const SurfaceOptions& surfaces);

}  // namespace radfmm
