// The suite's multi-agent stage (the paper's Fig. 13): 2 and 3 agents walking the same
// path in turns, practical conditions, UWB ranges between the agents' tags; the pairwise
// relative distance and angle errors of every tracker.
#include <algorithm>

#include "rovar/eval/metrics.hpp"
#include "suite_internal.hpp"

namespace rovar::experiments {

std::vector<MultiAgentResult> RunMultiAgentStage(const SuiteContext& context) {
  const SuiteOptions& options = context.options();
  // Quick: one trained recording per agent count; else a trained and an unseen one.
  std::vector<std::string> environments = {SuiteContext::SetEnvironments("trained").front()};
  if (!options.quick) environments.push_back(SuiteContext::SetEnvironments("unseen").front());
  const int total = 2 * static_cast<int>(environments.size());
  std::vector<MultiAgentResult> out;
  int done = 0;
  context.Progress("multi-agent", 0, total, "2 and 3 agents");
  for (const int agents : {2, 3}) {
    MultiAgentResult result;
    result.agents = agents;
    for (size_t e = 0; e < environments.size(); ++e) {
      sim::SimOptions sim;
      sim.conditions = "practical";
      sim.agents = agents;
      sim.inter_agent_ranges = true;
      sim.laps = options.quick ? 1 : 2;
      sim.seed = options.seed + 200 + 10 * agents + e;
      const Recording recording = context.Simulate(context.Environment(environments[e]), sim);
      const std::string name = environments[e] + "-practical-" + std::to_string(agents) +
                               "agents-" + std::to_string(sim.seed);
      result.recordings.push_back(name);
      for (const std::string& method : options.methods) {
        const Trajectories estimate =
            RunTracker(method, context.Config(method, recording), recording);
        for (const eval::PairResult& pair : eval::ComputeRelativeErrors(estimate, recording)) {
          std::vector<double>& d = result.distance_m[method];
          std::vector<double>& a = result.angle_deg[method];
          d.insert(d.end(), pair.distance_errors_m.begin(), pair.distance_errors_m.end());
          a.insert(a.end(), pair.angle_errors_deg.begin(), pair.angle_errors_deg.end());
        }
      }
      context.Progress("multi-agent", ++done, total, name);
    }
    for (auto& [method, e] : result.distance_m) std::sort(e.begin(), e.end());
    for (auto& [method, e] : result.angle_deg) std::sort(e.begin(), e.end());
    out.push_back(std::move(result));
  }
  return out;
}

}  // namespace rovar::experiments
