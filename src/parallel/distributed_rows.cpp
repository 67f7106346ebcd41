#include "parallel/distributed_rows.hpp"

#include <algorithm>
#include <string>

#include "core/timer.hpp"
#include "parallel/mpi_session.hpp"

namespace radfmm {

namespace {

// Parameters that count or time a rank's own share of the rows (the near
// field's, methods/near_field_correction.hpp): the metrics give the whole
// job's figure (the sum of the counts, the pair counts then equal one
// process's; the sum of the bytes, more than one process's as every rank
// holds the band's per-source data; the slowest rank's seconds) and each
// rank's value, "rank_" + name.
constexpr const char* kShareCounts[] = {"near_pairs",          "near_exact_pairs",
                                        "near_exact_bytes",    "near_band_pairs",
                                        "near_band_bytes",     "near_candidates_zero_by_shape",
                                        "near_band_candidates_zero_by_shape"};
constexpr const char* kShareSeconds[] = {"near_exact_setup_seconds", "near_band_setup_seconds"};

class DistributedRows final : public GatherOperator {
 public:
  // Collective (every rank builds its share, then calls this): the shares'
  // figures are gathered once here, where every rank is in setup, not in
  // parameters(), which rank 0 alone calls.
  DistributedRows(std::unique_ptr<GatherOperator> op, std::vector<Index> starts)
      : op_(std::move(op)), starts_(std::move(starts)) {
    const nlohmann::json p = op_->parameters();
    const auto gather = [&](const char* key, bool seconds) {
      // Every rank has the same keys: they follow from the options
      if (!p.contains(key) || !p[key].is_number()) return;
      const std::vector<double> all = gatherToRoot(p[key].get<double>());
      if (!all.empty()) shares_.push_back({key, seconds, all});
    };
    for (const char* key : kShareCounts) gather(key, false);
    for (const char* key : kShareSeconds) gather(key, true);
  }

  std::string name() const override { return op_->name(); }

  void apply(const RgbField& x, RgbField& y) override {
    Timer own;
    op_->apply(x, y);
    const double ownSeconds = own.seconds();
    Timer exchange;
    allgatherRows(y, starts_);
    const double exchangeSeconds = exchange.seconds();
    stages_ = op_->lastApplyStages();
    stages_.push_back({"allgather", exchangeSeconds});
    rankSeconds_ = gatherToRoot(ownSeconds);  // one double per rank: negligible
  }

  std::vector<StageTime> lastApplyStages() const override { return stages_; }

  std::size_t setupBytes() const override { return op_->setupBytes(); }

  nlohmann::json parameters() const override {
    nlohmann::json j = op_->parameters();
    j["ranks"] = mpiSize();
    j["rank_row_starts"] = starts_;
    // On rank 0: each rank's time for its own rows in the last apply
    if (!rankSeconds_.empty()) j["rank_apply_seconds"] = rankSeconds_;
    for (const Share& s : shares_) {
      const std::string perRank = std::string("rank_") + s.key;
      if (s.seconds) {
        j[s.key] = *std::max_element(s.ranks.begin(), s.ranks.end());
        j[perRank] = s.ranks;
      } else {
        // Counts, exact in double below 2^53
        std::vector<long long> counts;
        long long total = 0;
        for (double v : s.ranks) {
          counts.push_back(static_cast<long long>(v));
          total += counts.back();
        }
        j[s.key] = total;
        j[perRank] = counts;
      }
    }
    return j;
  }

 private:
  std::unique_ptr<GatherOperator> op_;
  std::vector<Index> starts_;
  std::vector<StageTime> stages_;
  std::vector<double> rankSeconds_;
  struct Share {
    const char* key;
    bool seconds;              // a time (the slowest rank's), else a count (summed)
    std::vector<double> ranks;  // on rank 0: each rank's value
  };
  std::vector<Share> shares_;
};

}  // namespace

std::unique_ptr<GatherOperator> distributeRows(std::unique_ptr<GatherOperator> op,
                                               std::vector<Index> starts) {
  return std::make_unique<DistributedRows>(std::move(op), std::move(starts));
}

}  // namespace radfmm
