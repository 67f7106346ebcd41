#include "methods/block_visibility_correction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <span>
#include <stdexcept>
#include <utility>

#include "core/error.hpp"
#include "core/physical_memory.hpp"
#include "methods/mixed_pairs.hpp"
#include "methods/visibility_correction.hpp"

namespace radfmm {

SampledBlockCorrection sampleBlockCorrection(const Patches& patches,
                                             const FarFieldClassifier& classifier,
                                             const std::vector<std::pair<int, int>>& blocks,
                                             int samples, double memoryBytes) {
  // The source leaves of each target leaf (targets are disjoint leaves)
  std::map<int, std::vector<int>> sourcesOf;
  for (const auto& [target, source] : blocks) sourcesOf[target].push_back(source);
  const std::vector<std::pair<int, std::vector<int>>> targets(sourcesOf.begin(), sourcesOf.end());
  const Index n = patches.size();
  // Row i's entries, made by the one task of i's target leaf: the targets
  // must not share a receiver
  std::vector<char> owned(static_cast<std::size_t>(n), 0);
  for (const auto& [target, sources] : targets) {
    for (Index i : classifier.group(target)) {
      if (owned[static_cast<std::size_t>(i)]++) {
        throw std::logic_error("sampleBlockCorrection: target groups share a receiver");
      }
    }
  }
  std::vector<std::vector<std::pair<Index, double>>> rows(static_cast<std::size_t>(n));
  SampledBlockCorrection out;
  long long draws = 0, rays = 0;
  // The memory guard, as the per-pair rule's: stop every task once the
  // entries exceed the budget
  const double budget = memoryBytes > 0.0 ? memoryBytes : kVisibilityMemoryShare * physicalMemoryBytes();
  std::atomic<long long> entries{0};
  std::atomic<bool> overBudget{false};
  const auto count = static_cast<Index>(targets.size());
  // w_j >= x_j where x is a radiosity (E_j + rho_j H, mixed_pairs.hpp)
  const std::vector<double> bound = radiosityBounds(patches);
  const int k = samples;
#pragma omp parallel reduction(+ : draws, rays)
  {
    FarClassCounts mine;
    std::vector<double> flux;
#pragma omp for schedule(dynamic, 1)
    for (Index t = 0; t < count; ++t) {
      if (overBudget.load(std::memory_order_relaxed)) continue;
      const auto& [target, sources] = targets[static_cast<std::size_t>(t)];
      long long made = 0;
      for (Index i : classifier.group(target)) {
        auto& row = rows[static_cast<std::size_t>(i)];
        // The receiver's draws given to its blocks by what each can
        // remove, F x the radiosity bound: the largest gets k, the others
        // in proportion, at least one
        double largest = 0.0;
        flux.clear();
        for (int source : sources) {
          flux.push_back(classifier.occludableFlux(i, classifier.group(source), bound));
          largest = std::max(largest, flux.back());
        }
        for (std::size_t q = 0; q < sources.size(); ++q) {
          const int d = largest > 0.0 ? std::max(1, static_cast<int>(std::ceil(k * flux[q] / largest))) : 1;
          classifier.sampledOcclusion(i, classifier.group(sources[q]), row, mine, d);
          ++draws;
        }
        // One entry per column
        std::sort(row.begin(), row.end());
        std::size_t kept = 0;
        for (std::size_t e = 0; e < row.size(); ++e) {
          if (kept > 0 && row[kept - 1].first == row[e].first) {
            row[kept - 1].second += row[e].second;
          } else {
            row[kept++] = row[e];
          }
        }
        row.resize(kept);
        row.shrink_to_fit();  // the draws before merging took more: the guard counts what stays
        made += static_cast<long long>(kept);
      }
      if (static_cast<double>(entries += made) * kSampledBytesPerEntry > budget) overBudget = true;
    }
    rays += mine.rays;
  }
  if (overBudget) {
    throw InputError(fmt::format(
        "--visibility-memory: the sampled blocks' entries would need more than {:.2f} GiB (over {} "
        "entries found before stopping); raise --visibility-memory (GiB) or lower --visibility-samples",
        budget / (1 << 30), entries.load()));
  }
  out.draws = draws;
  out.rays = rays;
  out.c.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Index i = 0; i < n; ++i) {
    out.c.start[static_cast<std::size_t>(i) + 1] =
        out.c.start[static_cast<std::size_t>(i)] + static_cast<std::int64_t>(rows[static_cast<std::size_t>(i)].size());
  }
  out.c.column.reserve(static_cast<std::size_t>(out.c.start.back()));
  out.c.value.reserve(static_cast<std::size_t>(out.c.start.back()));
  for (auto& row : rows) {
    for (const auto& [j, v] : row) {
      out.c.column.push_back(static_cast<int>(j));
      out.c.value.push_back(v);
    }
    std::vector<std::pair<Index, double>>().swap(row);
  }
  return out;
}

}  // namespace radfmm
