#include "parallel/distributed_rows.hpp"

#include "core/timer.hpp"
#include "parallel/mpi_session.hpp"

namespace radfmm {

namespace {

class DistributedRows final : public GatherOperator {
 public:
  DistributedRows(std::unique_ptr<GatherOperator> op, std::vector<Index> starts)
      : op_(std::move(op)), starts_(std::move(starts)) {}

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
    return j;
  }

 private:
  std::unique_ptr<GatherOperator> op_;
  std::vector<Index> starts_;
  std::vector<StageTime> stages_;
  std::vector<double> rankSeconds_;
};

}  // namespace

std::unique_ptr<GatherOperator> distributeRows(std::unique_ptr<GatherOperator> op,
                                               std::vector<Index> starts) {
  return std::make_unique<DistributedRows>(std::move(op), std::move(starts));
}

}  // namespace radfmm
