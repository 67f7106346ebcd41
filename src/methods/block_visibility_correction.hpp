#pragma once
// Visibility sampled per receiver and source block (--visibility-grain
// block; issue 12). The per-pair rule (methods/visibility_correction.hpp)
// traces k segments for every patch pair of the blocks a fast method sums
// pair by pair and stores C_ij = -(1 - V_ij) F_ij. The block grain traces
// k_ib segments per receiver i and source leaf b instead, drawn with
// probability F_ij / F_ib (FarFieldClassifier::sampledOcclusion), and
// stores for each cut one entry -F_ib / k_ib at its source j:
//
//   (C x)_i = -(F_ib / k_ib) sum_{cut draws r} x_{j_r}
//
// an estimate of -sum_j (1 - V_ij) F_ij x_j for any x (stratified draws
// rotated by a hash of the receiver and block, segments hashed apart:
// unbiased over the hash, deterministic for a given block), with about
// 1/|b| of the rays. k_ib is k (--visibility-samples) for the block that
// can remove the most of i's light (F_ib times its sources' radiosity
// bound) and in proportion for the others, at least 1: on scene C at
// N = 2e4 that halves the rays of k for every block at k = 16 (1,547 ->
// 760 per patch, mean abs 1.2e-3 -> 1.5e-3), and at k = 64 gives 0.027 /
// 8.1e-4 for 1,512 rays per patch where k for every block gives 0.048 /
// 1.2e-3 for 1,547. The x of the drawn sources enters, so a shadow that
// darkens the very sources a receiver cannot see is estimated right (one
// visible fraction per receiver and leaf, x-blind, erred by 1.6e-3 mean
// abs on scene C at N = 5,048 with exact fractions). Each block is first
// screened with a few segments per receiver (screenBlock): dropped by the
// method where all are cut, summed whole where none is, sampled only
// where they disagree. Not exact: the estimate's noise and the screen's
// misses are the price of the rays; README, "Visibility", has the trade.
// F is the point rule: under --form-factor polygon the near field's exact
// and band terms are not corrected.

#include <utility>
#include <vector>

#include "methods/far_field_occlusion.hpp"
#include "methods/visibility_correction_rows.hpp"
#include "scene/patches.hpp"

namespace radfmm {

struct SampledBlockCorrection {
  CorrectionRows c;        // N by N, its entries the cut draws
  long long draws = 0;     // (receiver, block) pairs sampled
  long long rays = 0;
};

// The bytes an entry takes while built and kept (a row's pair, then the
// compressed column and value).
inline constexpr double kSampledBytesPerEntry = 16 + 4 + 8;

// samples: k, the draws of a receiver's block that can remove the most
// flux (F_ib times the sources' radiosity bound, radiosityBounds); its
// other blocks get draws in proportion, at least one.
// blocks: directed (receivers of target gather source), in the
// classifier's groups, target groups disjoint; the blocks whose screen
// disagreed. Throws InputError naming --visibility-memory as soon as the
// entries found would take more than memoryBytes (0: the
// kVisibilityMemoryShare of the machine's memory).
SampledBlockCorrection sampleBlockCorrection(const Patches& patches,
                                             const FarFieldClassifier& classifier,
                                             const std::vector<std::pair<int, int>>& blocks,
                                             int samples, double memoryBytes = 0.0);

}  // namespace radfmm
