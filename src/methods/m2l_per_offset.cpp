#include "methods/m2l_per_offset.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <map>
#include <stdexcept>
#include <tuple>

#include "core/timer.hpp"
#include "methods/m2l_kernel.hpp"
#include "methods/m2l_low_rank.hpp"
#include "methods/m2l_offsets.hpp"

namespace radfmm {
namespace {

// Entries per matrix product: their multipoles and locals (3P x 3 each)
// are two blocks of 288 KB in float at P = 125, beside the operator's 562 KB
constexpr size_t kBatchEntries = 64;

// The range finder's first sketch for an operator with a planar side
constexpr Eigen::Index kPlanarFirstSamples = 24;

// A signed permutation R of the axes, (R d)_k = sign_k d_axis[k], and the
// entry's key in R's frame: R maps the offset to its canonical form (|q|
// sorted descending, all >= 0; ties in axis order), the symmetric key of
// m2l_offsets.hpp.
struct AxisMap {
  std::array<int, 3> axis{0, 1, 2};
  std::array<int, 3> sign{1, 1, 1};
  int id() const { return ((axis[0] * 3 + axis[1]) * 3 + axis[2]) * 8 + (sign[0] < 0) * 4 + (sign[1] < 0) * 2 + (sign[2] < 0); }
};

// An operator's key: the offset's (symmetric) key and, for a planar side,
// its normal in the key's frame (zero for a tensor side)
struct OperatorKey {
  M2lKey offset;
  std::array<double, 3> target{}, source{};
  bool planarTarget = false, planarSource = false;
  bool operator<(const OperatorKey& o) const {
    return std::tie(offset, planarTarget, planarSource, target, source) <
           std::tie(o.offset, o.planarTarget, o.planarSource, o.target, o.source);
  }
};

AxisMap canonical(const M2lKey& key) {
  AxisMap r;
  const auto mag = [&](int d) { return key[static_cast<size_t>(d)] < 0 ? -key[static_cast<size_t>(d)] : key[static_cast<size_t>(d)]; };
  std::stable_sort(r.axis.begin(), r.axis.end(), [&](int x, int y) { return mag(x) > mag(y); });
  for (int k = 0; k < 3; ++k) r.sign[static_cast<size_t>(k)] = key[static_cast<size_t>(r.axis[static_cast<size_t>(k)])] < 0 ? -1 : 1;
  return r;
}

}  // namespace

template <typename Real>
M2lPerOffset<Real>::M2lPerOffset(const BoxTree& tree, const InteractionList& far, const ChebyshevBasis& basis,
                                 int minEntries, double rankTolerance, bool bySymmetry, int taskEntries,
                                 const PlanarNodes& planar)
    : rows_(3 * basis.points()) {
  Timer timer;
  const int p = basis.points(), q = basis.order();
  // The far entries by key (by symmetric key: each with the map into its
  // key's frame), in entry order within a key
  const auto nodes = static_cast<int>(far.begin.size()) - 1;
  std::vector<int> targetOf(static_cast<size_t>(far.entries()));
  std::vector<AxisMap> mapOf(static_cast<size_t>(far.entries()));
  // The planar nodes' normals, as the passes' Real normals
  normal_.assign(static_cast<size_t>(tree.nodes()), {Real(0), Real(0), Real(0)});
  const auto isPlanar = [&](int node) { return !planar.empty() && planar.planar[static_cast<size_t>(node)]; };
  for (int n = 0; n < tree.nodes(); ++n) {
    if (!isPlanar(n)) continue;
    ++planarNodes_;
    for (int d = 0; d < 3; ++d) {
      normal_[static_cast<size_t>(n)][static_cast<size_t>(d)] = static_cast<Real>(planar.normal[static_cast<size_t>(n)][d]);
    }
  }
  std::map<OperatorKey, std::vector<Index>> groups;
  for (int t = 0; t < nodes; ++t) {
    for (Index k = far.begin[static_cast<size_t>(t)]; k < far.begin[static_cast<size_t>(t) + 1]; ++k) {
      const auto u = static_cast<size_t>(k);
      const int source = far.source[u];
      targetOf[u] = t;
      OperatorKey key{scaleFreeKey(tree, t, source)};
      if (bySymmetry) {
        mapOf[u] = canonical(key.offset);
        const M2lKey original = key.offset;
        for (int d = 0; d < 3; ++d) {
          key.offset[static_cast<size_t>(d)] = mapOf[u].sign[static_cast<size_t>(d)] * original[static_cast<size_t>(mapOf[u].axis[static_cast<size_t>(d)])];
        }
      }
      // A planar side's normal in the key's frame: (R n)_d = sign_d n_axis[d]
      // (the identity without symmetry)
      const auto inFrame = [&](int node) {
        const auto& n = normal_[static_cast<size_t>(node)];
        std::array<double, 3> out{};
        for (int d = 0; d < 3; ++d) {
          out[static_cast<size_t>(d)] = mapOf[u].sign[static_cast<size_t>(d)] * static_cast<double>(n[static_cast<size_t>(mapOf[u].axis[static_cast<size_t>(d)])]);
        }
        return out;
      };
      if (isPlanar(t)) key.planarTarget = true, key.target = inFrame(t);
      if (isPlanar(source)) key.planarSource = true, key.source = inFrame(source);
      groups[key].push_back(k);
    }
  }
  // Each map used, as row indices: v'[r'] = sign[r'] v[from[r']] takes a
  // 3P vector (component i at point a in row i P + a) into R's frame, and
  // v[from[r']] = sign[r'] v'[r'] back. R takes point a, u_a, to point
  // sigma(a), R u_a: per axis k, digit a_axis[k], mirrored where sign_k < 0
  // (the Chebyshev points are symmetric about 0).
  const auto addMap = [&](const AxisMap& r) {
    const int id = r.id();
    if (mapIndex_.count(id)) return mapIndex_[id];
    Relabel m;
    m.from.resize(static_cast<size_t>(rows_));
    m.sign.resize(static_cast<size_t>(rows_));
    m.point.resize(static_cast<size_t>(p));
    for (int a = 0; a < p; ++a) {
      const int digit[3] = {a / (q * q), (a / q) % q, a % q};
      int c[3];
      for (int k = 0; k < 3; ++k) {
        const int dgt = digit[r.axis[static_cast<size_t>(k)]];
        c[k] = r.sign[static_cast<size_t>(k)] > 0 ? dgt : q - 1 - dgt;
      }
      const int sigma = (c[0] * q + c[1]) * q + c[2];
      for (int k = 0; k < 3; ++k) {
        const auto row = static_cast<size_t>(k * p + sigma);
        m.from[row] = r.axis[static_cast<size_t>(k)] * p + a;
        m.sign[row] = static_cast<Real>(r.sign[static_cast<size_t>(k)]);
      }
      m.point[static_cast<size_t>(sigma)] = a;
    }
    // The inverses, so that the scatter back is a gather too (it vectorises)
    m.back.assign(static_cast<size_t>(rows_), -1);
    m.backSign.resize(static_cast<size_t>(rows_));
    m.pointBack.assign(static_cast<size_t>(p), -1);
    for (int row = 0; row < rows_; ++row) {
      const auto f = static_cast<size_t>(m.from[static_cast<size_t>(row)]);
      if (m.back[f] >= 0) {
        throw std::logic_error("M2lPerOffset: a relabel that is not a permutation");
      }
      m.back[f] = row;
      m.backSign[f] = m.sign[static_cast<size_t>(row)];
    }
    for (int a = 0; a < p; ++a) {
      const auto f = static_cast<size_t>(m.point[static_cast<size_t>(a)]);
      if (m.pointBack[f] >= 0) {
        throw std::logic_error("M2lPerOffset: a relabel that is not a permutation");
      }
      m.pointBack[f] = a;
    }
    const int index = static_cast<int>(relabels_.size());
    relabels_.push_back(std::move(m));
    mapIndex_[id] = index;
    return index;
  };
  covered_.assign(static_cast<size_t>(far.entries()), 0);
  const UnitAxes<double> axes(basis);
  const UnitGrid<double> grid = axes.view();

  // Normals split an offset's entries: a planar group too small for its
  // own operator joins its offset's tensor operator, which covers what the
  // offset alone would (an offset of at least minEntries entries). An own
  // operator for fewer, minEntries / 4, was measured (before the node
  // normals were rounded, 12d6bfc): B at 1e6, 4x the operators, 3 s more
  // setup, 200 MB more, the same M2L time.
  std::map<M2lKey, Index> perOffset;
  for (const auto& [key, entries] : groups) perOffset[key.offset] += static_cast<Index>(entries.size());
  std::map<OperatorKey, std::vector<Index>> covering;
  for (const auto& [key, entries] : groups) {
    const bool own = static_cast<Index>(entries.size()) >= minEntries;
    if (!own && perOffset[key.offset] < minEntries) continue;
    auto& to = covering[own ? key : OperatorKey{key.offset}];
    to.insert(to.end(), entries.begin(), entries.end());
  }
  std::vector<const std::vector<Index>*> kept;
  std::vector<const OperatorKey*> keptKey;
  for (auto& [key, entries] : covering) {
    std::sort(entries.begin(), entries.end());  // far's order within a key
    kept.push_back(&entries);
    keptKey.push_back(&key);
  }
  // One operator per covering key: the unit pair of its first entry, the
  // keys spread over the threads (each factorisation's random signs
  // seeded by its key's index, so that it does not depend on the thread)
  const auto keys = static_cast<Index>(kept.size());
  ops_.resize(static_cast<size_t>(keys));
  std::vector<LowRank> factors(static_cast<size_t>(keys));
#pragma omp parallel for schedule(dynamic, 1)
  for (Index i = 0; i < keys; ++i) {
    const auto first = static_cast<size_t>(kept[static_cast<size_t>(i)]->front());
    const auto t0 = static_cast<size_t>(targetOf[first]), s0 = static_cast<size_t>(far.source[first]);
    const double ht = tree.halfWidth[t0];
    const Vec3 offset = (tree.centre[s0] - tree.centre[t0]) / ht;
    Vec3 inFrame = offset;  // R offset
    for (int d = 0; d < 3; ++d) inFrame[d] = mapOf[first].sign[static_cast<size_t>(d)] * offset[mapOf[first].axis[static_cast<size_t>(d)]];
    const OperatorKey& key = *keptKey[static_cast<size_t>(i)];
    const Vec3 nt(key.target[0], key.target[1], key.target[2]), ns(key.source[0], key.source[1], key.source[2]);
    const Eigen::MatrixXd k = m2lMatrix(grid, inFrame, tree.halfWidth[s0] / ht, 1.0, key.planarTarget ? &nt : nullptr,
                                        key.planarSource ? &ns : nullptr);
    Operator& op = ops_[static_cast<size_t>(i)];
    op.planarTarget = key.planarTarget;
    op.planarSource = key.planarSource;
    if (rankTolerance > 0.0) {
      LowRank& f = factors[static_cast<size_t>(i)];
      // A planar side's P rows or columns: rank ~10 at 1e-5 (B), so a
      // first sketch of 24 instead of a full SVD of P x P
      const bool planarSide = key.planarTarget || key.planarSource;
      f = lowRank(k, rankTolerance, static_cast<std::uint64_t>(i), planarSide ? kPlanarFirstSamples : kFirstSamples);
      op.left = f.left.cast<Real>();
      op.right = f.right.cast<Real>();
      op.truncated = true;
      f.left.resize(0, 0);  // the counts stay
      f.right.resize(0, 0);
    } else {
      op.left = k.cast<Real>();
    }
  }
  for (Index i = 0; i < keys; ++i) {
    const Operator& op = ops_[static_cast<size_t>(i)];
    const LowRank& f = factors[static_cast<size_t>(i)];
    rankSum_ += op.truncated ? op.right.rows() : op.left.rows();
    maxRank_ = std::max(maxRank_, op.truncated ? op.right.rows() : Eigen::Index{0});
    sampleSum_ += f.samples;
    largestResidual_ = std::max(largestResidual_, f.residual);
    jacobiFallbacks_ += f.jacobi;
  }
  // Each covered entry's operator and relabelling
  std::vector<int> opOf(static_cast<size_t>(far.entries()), -1), relabelOf(opOf.size(), -1);
  for (Index i = 0; i < keys; ++i) {
    for (Index e : *kept[static_cast<size_t>(i)]) {
      const auto u = static_cast<size_t>(e);
      opOf[u] = static_cast<int>(i);
      covered_[u] = 1;
      const AxisMap& r = mapOf[u];
      const bool identity = r.axis == std::array<int, 3>{0, 1, 2} && r.sign == std::array<int, 3>{1, 1, 1};
      relabelOf[u] = identity ? -1 : addMap(r);
    }
    const auto count = static_cast<Index>(kept[static_cast<size_t>(i)]->size());
    coveredEntries_ += count;
    const OperatorKey& key = *keptKey[static_cast<size_t>(i)];
    if (key.planarTarget && key.planarSource) planarEntries_ += count;
    if (key.planarTarget != key.planarSource) halfPlanarEntries_ += count;
    if (key.planarTarget || key.planarSource) continue;
    for (Index e : *kept[static_cast<size_t>(i)]) {
      mergedEntries_ += isPlanar(targetOf[static_cast<size_t>(e)]) || isPlanar(far.source[static_cast<size_t>(e)]);
    }
  }
  // The planar sides' nodes, each once, in node order
  sourceIndex_.assign(static_cast<size_t>(tree.nodes()), -1);
  targetIndex_.assign(sourceIndex_.size(), -1);
  for (Index i = 0; i < keys; ++i) {
    const OperatorKey& key = *keptKey[static_cast<size_t>(i)];
    for (Index e : *kept[static_cast<size_t>(i)]) {
      if (key.planarSource) sourceIndex_[static_cast<size_t>(far.source[static_cast<size_t>(e)])] = 0;
      if (key.planarTarget) targetIndex_[static_cast<size_t>(targetOf[static_cast<size_t>(e)])] = 0;
    }
  }
  for (int n = 0; n < tree.nodes(); ++n) {
    const auto u = static_cast<size_t>(n);
    if (sourceIndex_[u] == 0) sourceIndex_[u] = static_cast<int>(planarSources_.size()), planarSources_.push_back(n);
    if (targetIndex_[u] == 0) targetIndex_[u] = static_cast<int>(planarTargets_.size()), planarTargets_.push_back(n);
  }
  // The tasks: consecutive targets with about taskEntries covered entries,
  // their entries by operator
  std::vector<Index> task;
  const auto closeTask = [&] {
    if (task.empty()) return;
    std::stable_sort(task.begin(), task.end(), [&](Index a, Index b) { return opOf[static_cast<size_t>(a)] < opOf[static_cast<size_t>(b)]; });
    for (size_t i = 0; i < task.size();) {
      const int op = opOf[static_cast<size_t>(task[i])];
      size_t j = i;
      while (j < task.size() && opOf[static_cast<size_t>(task[j])] == op && j - i < kBatchEntries) ++j;
      batches_.push_back({op, static_cast<Index>(entries_.size() + i), static_cast<Index>(entries_.size() + j)});
      i = j;
    }
    for (Index e : task) {
      const auto u = static_cast<size_t>(e);
      const double h = tree.halfWidth[static_cast<size_t>(targetOf[u])];
      entries_.push_back({targetOf[u], far.source[u], static_cast<Real>(1.0 / (h * h)), relabelOf[u]});
    }
    taskBegin_.push_back(static_cast<Index>(batches_.size()));
    task.clear();
  };
  for (int t = 0; t < nodes; ++t) {
    for (Index k = far.begin[static_cast<size_t>(t)]; k < far.begin[static_cast<size_t>(t) + 1]; ++k) {
      if (covered_[static_cast<size_t>(k)]) task.push_back(k);
    }
    if (task.size() >= static_cast<size_t>(taskEntries)) closeTask();
  }
  closeTask();
  setupSeconds_ = timer.seconds();
}

template <typename Real>
std::size_t M2lPerOffset<Real>::bytes() const {
  std::size_t b = covered_.size() + sizeof(Entry) * entries_.size() + sizeof(Batch) * batches_.size() +
                  sizeof(Index) * taskBegin_.size();
  for (const Relabel& r : relabels_) {
    b += (r.from.size() + r.point.size() + r.back.size() + r.pointBack.size()) * sizeof(int) +
         (r.sign.size() + r.backSign.size()) * sizeof(Real);
  }
  b += normal_.size() * sizeof(normal_[0]) +
       sizeof(int) * (planarSources_.size() + planarTargets_.size() + sourceIndex_.size() + targetIndex_.size());
  for (const Operator& op : ops_) b += sizeof(Real) * static_cast<std::size_t>(op.left.size() + op.right.size());
  return b;
}

namespace {

// to[k] = sign[k] from[index[k]] for k < count (index null: from[k], and
// sign must then be null too; sign null: 1): a relabel's gather, in a loop
// that vectorises (gathers instead of one scalar load and store per value)
template <typename Real>
inline void gatherColumn(Real* __restrict to, const Real* __restrict from,
                         const int* __restrict index, const Real* __restrict sign, int count) {
  assert(index || !sign);
  if (!index) {
    std::copy(from, from + count, to);
  } else if (!sign) {
#pragma omp simd
    for (int k = 0; k < count; ++k) to[k] = from[index[k]];
  } else {
#pragma omp simd
    for (int k = 0; k < count; ++k) to[k] = sign[k] * from[index[k]];
  }
}

// to[k] += (scale sign[k]) from[index[k]] for k < count (index null:
// from[k], and sign must then be null too; sign null: scale alone): the
// scatter back through a relabel's inverse, each to[k] receiving the same
// one product the scatter gave it
template <typename Real>
inline void addGatheredColumn(Real* __restrict to, const Real* __restrict from,
                              const int* __restrict index, const Real* __restrict sign, Real scale,
                              int count) {
  assert(index || !sign);
  if (!index) {
#pragma omp simd
    for (int k = 0; k < count; ++k) to[k] += scale * from[k];
  } else if (!sign) {
#pragma omp simd
    for (int k = 0; k < count; ++k) to[k] += scale * from[index[k]];
  } else {
#pragma omp simd
    for (int k = 0; k < count; ++k) to[k] += scale * sign[k] * from[index[k]];
  }
}

}  // namespace

template <typename Real>
void M2lPerOffset<Real>::apply(const Real* multipoles, const std::vector<int>& mSlot, Real* locals,
                               const std::vector<int>& lSlot) const {
  const auto block = static_cast<size_t>(3 * rows_);  // 9P values per node
  const int points = rows_ / 3;
  const auto compact = static_cast<size_t>(rows_);  // a planar node's P x 3 values
  using Map = Eigen::Map<Matrix>;
  using ConstMap = Eigen::Map<const Matrix>;
  const Index tasks = this->tasks();
  // The planar sides' P x 3 values: n_S . M of each source, made once, and
  // each target's l, added to its local as n_T (x) l once (a third of the
  // values each entry would gather and scatter)
  std::vector<Real> sourceValues(planarSources_.size() * compact), targetValues(planarTargets_.size() * compact, Real(0));
  const auto sources = static_cast<Index>(planarSources_.size()), targets = static_cast<Index>(planarTargets_.size());
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (Index k = 0; k < sources; ++k) {
      const int node = planarSources_[static_cast<size_t>(k)];
      const ConstMap from(multipoles + static_cast<size_t>(mSlot[static_cast<size_t>(node)]) * block, rows_, 3);
      const auto& ns = normal_[static_cast<size_t>(node)];
      Real* to = sourceValues.data() + static_cast<size_t>(k) * compact;
      for (int ch = 0; ch < 3; ++ch) {
        for (int b = 0; b < points; ++b) {
          to[ch * points + b] = ns[0] * from(b, ch) + ns[1] * from(points + b, ch) + ns[2] * from(2 * points + b, ch);
        }
      }
    }
    // Each thread's blocks. Eigen keeps its products serial inside a team
    // of more than one thread, or when one thread is allowed: mlfmm calls
    // this from serial code, so one of the two holds and the blocking (hence
    // the sums) is the same for any thread count. Called from a team of one
    // while more threads are allowed (nested, or OMP_DYNAMIC), Eigen would
    // thread a product and block it otherwise.
    const auto width = 3 * static_cast<Eigen::Index>(kBatchEntries);
    Matrix m(rows_, width), l(rows_, width), mid(maxRank_, width);
#pragma omp for schedule(dynamic, 1)
    for (Index task = 0; task < tasks; ++task) {
      for (Index bi = taskBegin_[static_cast<size_t>(task)]; bi < taskBegin_[static_cast<size_t>(task) + 1]; ++bi) {
        const Batch& batch = batches_[static_cast<size_t>(bi)];
        const Operator& op = ops_[static_cast<size_t>(batch.op)];
        const auto n = static_cast<size_t>(batch.end - batch.begin);
        const Entry* entries = entries_.data() + batch.begin;
        const auto cols = 3 * static_cast<Eigen::Index>(n);
        // Gather (into the key's frame), multiply, scatter (back)
        const Eigen::Index sourceRows = op.planarSource ? points : rows_, targetRows = op.planarTarget ? points : rows_;
        for (size_t e = 0; e < n; ++e) {
          const Entry& x = entries[e];
          const auto col = 3 * static_cast<Eigen::Index>(e);
          const Relabel* r = x.relabel < 0 ? nullptr : &relabels_[static_cast<size_t>(x.relabel)];
          if (op.planarSource) {
            // n_S . M is the same in the key's frame: its points relabelled
            const Real* from = sourceValues.data() + static_cast<size_t>(sourceIndex_[static_cast<size_t>(x.source)]) * compact;
            for (int ch = 0; ch < 3; ++ch) {
              gatherColumn<Real>(&m(0, col + ch), from + ch * points, r ? r->point.data() : nullptr,
                                 nullptr, points);
            }
            continue;
          }
          const ConstMap from(multipoles + static_cast<size_t>(mSlot[static_cast<size_t>(x.source)]) * block, rows_, 3);
          if (!r) {
            m.middleCols(col, 3) = from;
            continue;
          }
          for (int ch = 0; ch < 3; ++ch) {
            gatherColumn<Real>(&m(0, col + ch), from.data() + ch * rows_, r->from.data(),
                               r->sign.data(), rows_);
          }
        }
        if (op.truncated) {
          const auto rank = op.right.rows();
          mid.topLeftCorner(rank, cols).noalias() = op.right * m.topLeftCorner(sourceRows, cols);
          l.topLeftCorner(targetRows, cols).noalias() = op.left * mid.topLeftCorner(rank, cols);
        } else {
          l.topLeftCorner(targetRows, cols).noalias() = op.left * m.topLeftCorner(sourceRows, cols);
        }
        for (size_t e = 0; e < n; ++e) {
          const Entry& x = entries[e];
          const auto col = 3 * static_cast<Eigen::Index>(e);
          const Relabel* r = x.relabel < 0 ? nullptr : &relabels_[static_cast<size_t>(x.relabel)];
          if (op.planarTarget) {
            // The task owns its targets, so their l too
            Real* to = targetValues.data() + static_cast<size_t>(targetIndex_[static_cast<size_t>(x.target)]) * compact;
            for (int ch = 0; ch < 3; ++ch) {
              addGatheredColumn<Real>(to + ch * points, &l(0, col + ch),
                                      r ? r->pointBack.data() : nullptr, nullptr, x.scale, points);
            }
            continue;
          }
          Map to(locals + static_cast<size_t>(lSlot[static_cast<size_t>(x.target)]) * block, rows_, 3);
          if (!r) {
            to += x.scale * l.middleCols(col, 3);
            continue;
          }
          for (int ch = 0; ch < 3; ++ch) {
            addGatheredColumn<Real>(&to(0, ch), &l(0, col + ch), r->back.data(), r->backSign.data(),
                                    x.scale, rows_);
          }
        }
      }
    }
    // (after the loop's barrier: every task's l is in)
#pragma omp for schedule(static)
    for (Index k = 0; k < targets; ++k) {
      const int node = planarTargets_[static_cast<size_t>(k)];
      Map to(locals + static_cast<size_t>(lSlot[static_cast<size_t>(node)]) * block, rows_, 3);
      const auto& nt = normal_[static_cast<size_t>(node)];
      const Real* from = targetValues.data() + static_cast<size_t>(k) * compact;
      for (int ch = 0; ch < 3; ++ch) {
        for (int a = 0; a < points; ++a) {
          const Real v = from[ch * points + a];
          to(a, ch) += nt[0] * v;
          to(points + a, ch) += nt[1] * v;
          to(2 * points + a, ch) += nt[2] * v;
        }
      }
    }
  }
}

template <typename Real>
nlohmann::json toJson(const M2lPerOffset<Real>* op) {
  if (!op) {
    return {{"relabels", 0}, {"operators", 0}, {"covered_entries", 0}, {"planar_nodes", 0},
            {"planar_entries", 0}, {"half_planar_entries", 0}, {"planar_entries_merged", 0}, {"mean_rank", 0.0}, {"bytes", 0},
            {"tasks", 0}, {"batches", 0}, {"mean_samples", 0.0}, {"largest_range_residual", 0.0}, {"jacobi_fallbacks", 0},
            {"setup_seconds", 0.0}};
  }
  // A sum over the operators as a mean per operator
  const auto perOperator = [&](Index sum) {
    return op->operators() > 0 ? static_cast<double>(sum) / static_cast<double>(op->operators()) : 0.0;
  };
  return {{"relabels", op->relabels()},
          {"operators", op->operators()},
          {"covered_entries", op->coveredEntries()},
          {"planar_nodes", op->planarNodes()},
          {"planar_entries", op->planarEntries()},
          {"half_planar_entries", op->halfPlanarEntries()},
          {"planar_entries_merged", op->mergedEntries()},
          {"mean_rank", perOperator(op->rankSum())},
          {"bytes", op->bytes()},
          {"tasks", op->tasks()},
          {"batches", op->batches()},
          {"mean_samples", perOperator(op->sampleSum())},
          {"largest_range_residual", op->largestResidual()},
          {"jacobi_fallbacks", op->jacobiFallbacks()},
          {"setup_seconds", op->setupSeconds()}};
}

template class M2lPerOffset<float>;
template class M2lPerOffset<double>;
template nlohmann::json toJson(const M2lPerOffset<float>*);
template nlohmann::json toJson(const M2lPerOffset<double>*);

}  // namespace radfmm
