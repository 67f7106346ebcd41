#include "methods/m2l_per_offset.hpp"

#include <algorithm>
#include <array>
#include <map>

#include "core/timer.hpp"
#include "methods/m2l_kernel.hpp"
#include "methods/m2l_low_rank.hpp"
#include "methods/m2l_offsets.hpp"

namespace radfmm {
namespace {

// Entries per matrix product: their multipoles and locals (3P x 3 each)
// are two blocks of 288 KB in float at P = 125, beside the operator's 562 KB
constexpr size_t kBatchEntries = 64;

// A signed permutation R of the axes, (R d)_k = sign_k d_axis[k], and the
// entry's key in R's frame: R maps the offset to its canonical form (|q|
// sorted descending, all >= 0; ties in axis order), the symmetric key of
// m2l_offsets.hpp.
struct AxisMap {
  std::array<int, 3> axis{0, 1, 2};
  std::array<int, 3> sign{1, 1, 1};
  int id() const { return ((axis[0] * 3 + axis[1]) * 3 + axis[2]) * 8 + (sign[0] < 0) * 4 + (sign[1] < 0) * 2 + (sign[2] < 0); }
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
                                 int minEntries, double rankTolerance, bool bySymmetry, int taskEntries)
    : rows_(3 * basis.points()) {
  Timer timer;
  const int p = basis.points(), q = basis.order();
  // The far entries by key (by symmetric key: each with the map into its
  // key's frame), in entry order within a key
  const auto nodes = static_cast<int>(far.begin.size()) - 1;
  std::vector<int> targetOf(static_cast<size_t>(far.entries()));
  std::vector<AxisMap> mapOf(static_cast<size_t>(far.entries()));
  std::map<M2lKey, std::vector<Index>> groups;
  for (int t = 0; t < nodes; ++t) {
    for (Index k = far.begin[static_cast<size_t>(t)]; k < far.begin[static_cast<size_t>(t) + 1]; ++k) {
      const auto u = static_cast<size_t>(k);
      targetOf[u] = t;
      M2lKey key = scaleFreeKey(tree, t, far.source[u]);
      if (bySymmetry) {
        mapOf[u] = canonical(key);
        const M2lKey original = key;
        for (int d = 0; d < 3; ++d) {
          key[static_cast<size_t>(d)] = mapOf[u].sign[static_cast<size_t>(d)] * original[static_cast<size_t>(mapOf[u].axis[static_cast<size_t>(d)])];
        }
      }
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
    }
    const int index = static_cast<int>(relabels_.size());
    relabels_.push_back(std::move(m));
    mapIndex_[id] = index;
    return index;
  };
  covered_.assign(static_cast<size_t>(far.entries()), 0);
  std::array<std::vector<double>, 3> axes;
  for (int d = 0; d < 3; ++d) {
    for (int a = 0; a < p; ++a) axes[static_cast<size_t>(d)].push_back(basis.unit(a, d));
  }
  const UnitGrid<double> grid{axes[0].data(), axes[1].data(), axes[2].data(), p};

  // One operator per key with enough entries: the unit pair of its first,
  // the keys spread over the threads (each factorisation's random signs
  // seeded by its key's index, so that it does not depend on the thread)
  std::vector<const std::vector<Index>*> kept;
  for (const auto& [key, entries] : groups) {
    if (static_cast<Index>(entries.size()) >= minEntries) kept.push_back(&entries);
  }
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
    const Eigen::MatrixXd k = m2lMatrix(grid, inFrame, tree.halfWidth[s0] / ht, 1.0);
    Operator& op = ops_[static_cast<size_t>(i)];
    if (rankTolerance > 0.0) {
      LowRank& f = factors[static_cast<size_t>(i)];
      f = lowRank(k, rankTolerance, static_cast<std::uint64_t>(i));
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
    rankSum_ += op.truncated ? op.right.rows() : rows_;
    maxRank_ = std::max(maxRank_, op.truncated ? op.right.rows() : Eigen::Index{0});
    sampleSum_ += f.samples;
    largestResidual_ = std::max(largestResidual_, f.residual);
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
    coveredEntries_ += static_cast<Index>(kept[static_cast<size_t>(i)]->size());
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
  for (const Relabel& r : relabels_) b += r.from.size() * sizeof(int) + r.sign.size() * sizeof(Real);
  for (const Operator& op : ops_) b += sizeof(Real) * static_cast<std::size_t>(op.left.size() + op.right.size());
  return b;
}

template <typename Real>
void M2lPerOffset<Real>::apply(const Real* multipoles, const std::vector<int>& mSlot, Real* locals,
                               const std::vector<int>& lSlot) const {
  const auto block = static_cast<size_t>(3 * rows_);  // 9P values per node
  using Map = Eigen::Map<Matrix>;
  using ConstMap = Eigen::Map<const Matrix>;
  const Index tasks = this->tasks();
#pragma omp parallel
  {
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
        for (size_t e = 0; e < n; ++e) {
          const Entry& x = entries[e];
          const ConstMap from(multipoles + static_cast<size_t>(mSlot[static_cast<size_t>(x.source)]) * block, rows_, 3);
          const auto col = 3 * static_cast<Eigen::Index>(e);
          if (x.relabel < 0) {
            m.middleCols(col, 3) = from;
            continue;
          }
          const Relabel& r = relabels_[static_cast<size_t>(x.relabel)];
          for (int ch = 0; ch < 3; ++ch) {
            for (int row = 0; row < rows_; ++row) {
              m(row, col + ch) = r.sign[static_cast<size_t>(row)] * from(r.from[static_cast<size_t>(row)], ch);
            }
          }
        }
        if (op.truncated) {
          const auto rank = op.right.rows();
          mid.topLeftCorner(rank, cols).noalias() = op.right * m.leftCols(cols);
          l.leftCols(cols).noalias() = op.left * mid.topLeftCorner(rank, cols);
        } else {
          l.leftCols(cols).noalias() = op.left * m.leftCols(cols);
        }
        for (size_t e = 0; e < n; ++e) {
          const Entry& x = entries[e];
          Map to(locals + static_cast<size_t>(lSlot[static_cast<size_t>(x.target)]) * block, rows_, 3);
          const auto col = 3 * static_cast<Eigen::Index>(e);
          if (x.relabel < 0) {
            to += x.scale * l.middleCols(col, 3);
            continue;
          }
          const Relabel& r = relabels_[static_cast<size_t>(x.relabel)];
          for (int ch = 0; ch < 3; ++ch) {
            for (int row = 0; row < rows_; ++row) {
              to(r.from[static_cast<size_t>(row)], ch) += x.scale * r.sign[static_cast<size_t>(row)] * l(row, col + ch);
            }
          }
        }
      }
    }
  }
}

template <typename Real>
nlohmann::json toJson(const M2lPerOffset<Real>* op) {
  if (!op) {
    return {{"relabels", 0}, {"operators", 0}, {"covered_entries", 0}, {"mean_rank", 0.0}, {"bytes", 0},
            {"tasks", 0}, {"batches", 0}, {"mean_samples", 0.0}, {"largest_range_residual", 0.0},
            {"setup_seconds", 0.0}};
  }
  // A sum over the operators as a mean per operator
  const auto perOperator = [&](Index sum) {
    return op->operators() > 0 ? static_cast<double>(sum) / static_cast<double>(op->operators()) : 0.0;
  };
  return {{"relabels", op->relabels()},
          {"operators", op->operators()},
          {"covered_entries", op->coveredEntries()},
          {"mean_rank", perOperator(op->rankSum())},
          {"bytes", op->bytes()},
          {"tasks", op->tasks()},
          {"batches", op->batches()},
          {"mean_samples", perOperator(op->sampleSum())},
          {"largest_range_residual", op->largestResidual()},
          {"setup_seconds", op->setupSeconds()}};
}

template class M2lPerOffset<float>;
template class M2lPerOffset<double>;
template nlohmann::json toJson(const M2lPerOffset<float>*);
template nlohmann::json toJson(const M2lPerOffset<double>*);

}  // namespace radfmm
