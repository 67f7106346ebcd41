#include "methods/m2l_offsets.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace radfmm {
namespace {

using Key = std::array<std::int64_t, 5>;

std::int64_t quantise(double v) { return std::llround(v / kOffsetKeyResolution); }

// The number of distinct keys, the entries in keys that occur more than
// once, and the entries of the most common key (keys sorted in place).
struct Runs {
  Index distinct = 0, shared = 0, largest = 0;
};
Runs runs(std::vector<Key>& keys) {
  std::sort(keys.begin(), keys.end());
  Runs r;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    const auto n = static_cast<Index>(j - i);
    ++r.distinct;
    if (n > 1) r.shared += n;
    r.largest = std::max(r.largest, n);
    i = j;
  }
  return r;
}

}  // namespace

M2lKey scaleFreeKey(const BoxTree& tree, int target, int source) {
  const auto t = static_cast<size_t>(target), s = static_cast<size_t>(source);
  const double ht = tree.halfWidth[t];
  const Vec3 offset = (tree.centre[s] - tree.centre[t]) / ht;
  return {quantise(offset[0]), quantise(offset[1]), quantise(offset[2]), quantise(tree.halfWidth[s] / ht)};
}

M2lOffsetCount countM2lOffsets(const BoxTree& tree, const InteractionList& far, std::span<const int> classBegin) {
  const auto classOf = [&](int node) { return std::upper_bound(classBegin.begin(), classBegin.end(), node) - classBegin.begin(); };
  std::vector<Key> absolute, scaleFree, symmetric;
  M2lOffsetCount c;
  const auto nodes = static_cast<int>(far.begin.size()) - 1;
  for (int target = 0; target < nodes; ++target) {
    for (int source : far.of(target)) {
      const M2lKey key = scaleFreeKey(tree, target, source);
      std::array<std::int64_t, 3> q{key[0], key[1], key[2]};
      const std::int64_t ratio = key[3];
      // Half widths by their bits: equal nodes of one tree have equal ones
      const double ht = tree.halfWidth[static_cast<size_t>(target)], hs = tree.halfWidth[static_cast<size_t>(source)];
      absolute.push_back({q[0], q[1], q[2], std::bit_cast<std::int64_t>(hs), std::bit_cast<std::int64_t>(ht)});
      scaleFree.push_back({q[0], q[1], q[2], ratio, 0});
      // Signs and order of the axes dropped: |q| sorted descending
      for (auto& v : q) v = v < 0 ? -v : v;
      std::sort(q.begin(), q.end(), [](std::int64_t x, std::int64_t y) { return x > y; });
      symmetric.push_back({q[0], q[1], q[2], ratio, 0});
      if (classOf(target) == classOf(source)) ++c.sameClassEntries;
    }
  }
  c.entries = static_cast<Index>(absolute.size());
  c.absoluteKeys = runs(absolute).distinct;
  const Runs free = runs(scaleFree);
  c.scaleFreeKeys = free.distinct;
  c.entriesSharingKey = free.shared;
  c.largestKeyEntries = free.largest;
  const Runs sym = runs(symmetric);
  c.symmetricKeys = sym.distinct;
  c.largestSymmetricKeyEntries = sym.largest;
  return c;
}

nlohmann::json toJson(const M2lOffsetCount& c, std::size_t bytesPerKey) {
  return {{"entries", c.entries},
          {"same_class_entries", c.sameClassEntries},
          {"absolute_keys", c.absoluteKeys},
          {"scale_free_keys", c.scaleFreeKeys},
          {"symmetric_keys", c.symmetricKeys},
          {"entries_sharing_a_scale_free_key", c.entriesSharingKey},
          {"largest_scale_free_key_entries", c.largestKeyEntries},
          {"largest_symmetric_key_entries", c.largestSymmetricKeyEntries},
          {"dense_operator_bytes_per_key", bytesPerKey},
          {"dense_operator_bytes_scale_free", bytesPerKey * static_cast<std::size_t>(c.scaleFreeKeys)},
          {"dense_operator_bytes_symmetric", bytesPerKey * static_cast<std::size_t>(c.symmetricKeys)}};
}

}  // namespace radfmm
