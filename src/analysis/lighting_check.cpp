#include "analysis/lighting_check.hpp"

#include <fmt/format.h>

namespace radfmm {

namespace {

// Cosines below this count as 0: coplanar patches (a flat emitter's own
// triangles) get cosines of rounding size, ~1e-16, from vertices placed by
// interpolation, and would "light" each other by 1e-32.
constexpr double kNegligibleCosine = 1e-9;

// Patches of a shape tried as receivers and as sources: a strided sample,
// so that the check costs at most shapes^2 * kSample^2 pair tests whatever
// N is. A shape lit anywhere is lit over a large part (the scene's shapes
// are smooth surfaces or files of them), which a sample of 256 finds.
constexpr std::size_t kSample = 256;

// The two cosine signs of Eq. (2) for receiver i and source j.
bool canReceive(const Patches& p, Index i, Index j) {
  const Vec3 d = (p.centre.row(j) - p.centre.row(i)).transpose();
  const Vec3 ni = p.normal.row(i).transpose(), nj = p.normal.row(j).transpose();
  const double tiny = kNegligibleCosine * d.norm();
  return ni.dot(d) > tiny && -nj.dot(d) > tiny;
}

std::vector<Index> strided(const std::vector<Index>& all) {
  if (all.size() <= kSample) return all;
  std::vector<Index> some;
  for (std::size_t k = 0; k < kSample; ++k) some.push_back(all[k * all.size() / kSample]);
  return some;
}

}  // namespace

LightingReport checkLighting(const Patches& p, int shapes) {
  LightingReport report;
  const auto n = static_cast<std::size_t>(shapes);
  std::vector<std::vector<Index>> patchesOf(n), emittingOf(n);
  std::vector<bool> reflects(n, false), emits(n, false), receives(n, false);
  for (Index i = 0; i < p.size(); ++i) {
    const auto s = static_cast<std::size_t>(p.shape[static_cast<std::size_t>(i)]);
    patchesOf[s].push_back(i);
    if (p.rho.row(i).maxCoeff() > 0.0) reflects[s] = true;
    if (p.emission.row(i).maxCoeff() > 0.0) {
      emits[s] = true;
      emittingOf[s].push_back(i);
      report.hasEmitters = true;
    }
  }
  if (!report.hasEmitters) return report;
  std::vector<std::vector<Index>> sample(n), emittingSample(n);
  for (std::size_t s = 0; s < n; ++s) {
    sample[s] = strided(patchesOf[s]);
    emittingSample[s] = strided(emittingOf[s]);
  }
  const auto reaches = [&](const std::vector<Index>& sources, std::size_t receiver) {
    for (const Index i : sample[receiver]) {
      for (const Index j : sources) {
        if (i != j && canReceive(p, i, j)) return true;
      }
    }
    return false;
  };
  // Light spreads from the emitters to the shapes they face, then from the
  // reflecting shapes so lit to the ones they face, until nothing changes
  // (indirect light: a ceiling beside a downward light is lit by the walls)
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t s = 0; s < n; ++s) {
      if (receives[s]) continue;
      for (std::size_t t = 0; t < n && !receives[s]; ++t) {
        if (emits[t] && reaches(emittingSample[t], s)) receives[s] = true;
        if (!receives[s] && receives[t] && reflects[t] && reaches(sample[t], s)) {
          receives[s] = true;
        }
      }
      if (receives[s]) {
        changed = true;
        report.emittersLightSomething = true;
      }
    }
  }
  for (std::size_t s = 0; s < n; ++s) {
    if (reflects[s] && !emits[s] && !receives[s]) report.unlitShapes.push_back(static_cast<int>(s));
  }
  return report;
}

std::vector<std::string> lightingWarnings(const LightingReport& report,
                                          const std::vector<std::string>& shapeNames) {
  std::vector<std::string> lines;
  if (!report.hasEmitters) {
    lines.push_back("no shape emits (every E is 0): every radiosity will be 0");
    return lines;
  }
  if (!report.emittersLightSomething) {
    lines.push_back(
        "the emitters light nothing: no emitting triangle faces a triangle that faces it, so "
        "every radiosity will be its E (check the corner order of the emitters and the lit "
        "shapes: it sets the normal, method.md Eq. 2)");
    return lines;
  }
  for (const int s : report.unlitShapes) {
    lines.push_back(fmt::format(
        "shape '{}' faces away from every emitter and every lit surface: its radiosity will be "
        "exactly 0; if it should be lit, reverse its corner order (it sets the normal)",
        shapeNames[static_cast<std::size_t>(s)]));
  }
  return lines;
}

}  // namespace radfmm
