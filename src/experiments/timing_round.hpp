#pragma once
// One timing round of a configuration (experiments/timing_stats.hpp says
// why a sweep is timed in rounds): its setup time, its timed applies with
// their stages, and the machine's load around them; and a run's timing
// fields combined over every round it holds.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.hpp"
#include "experiments/timing_stats.hpp"
#include "methods/gather_operator.hpp"

namespace radfmm {

struct RoundTimes {
  double setup = 0.0;
  std::vector<double> applies;
  std::map<std::string, std::vector<double>> stages;
  std::vector<LoadSample> load;
  LoadSample before, after;
  bool remeasured = false;
};

// Tops the round up to `timedApplies` applies on x; measured while other
// work held the cores, it is measured again once (and then flagged).
void finishRound(GatherOperator& op, const RgbField& x, int timedApplies, RoundTimes& t);

// The round as a run file stores it (an entry of result["rounds"]).
nlohmann::json toJson(const RoundTimes& t);

// The result's timing fields from its rounds (result["rounds"]): times,
// intervals and stage medians over every round, the load of the worst.
void combineTimings(nlohmann::json& result);

}  // namespace radfmm
