#pragma once
// The factor graph's node inputs (node_input.hpp) built incrementally from live
// measurement streams: the online counterpart of BuildNodeInputs (graph_inputs.hpp) for
// a device, "push a measurement, pop the nodes that are complete". The same rules and
// the same functions (rf::MotionPropagator, rf::BuildAnchorReadings, rf::AnnotateReadings,
// rf::ComputeRfFeatures, vo::ComputeVoFeatures) make the nodes, so that a recording
// replayed in time order gives the nodes BuildNodeInputs gives, up to the differences
// listed below.
//
// Streams: per agent, its UWB ranges, its VO samples, its IMU samples and its inter-agent
// ranges, each in non-decreasing time (VO, IMU: increasing). The measurement clock is the latest
// time pushed on any stream (all agents). A node is complete, and Pop() returns it, when:
//  - epoch node: the epoch is closed (the agent's next range starts a new epoch, or the
//    clock is more than epochs.max_span_s after its first range: in a time-ordered replay
//    no later range can join it), and the agent's VO has reached the node time (a sample
//    at or after it, so that the interval's end is interpolated as in the batch path), or
//    the clock is more than OnlineInputOptions::vo_wait_s past the node time (the node
//    then goes out with the VO there is: extrapolated by up to max_extrapolation_s, or
//    without VO); an agent that has sent no VO yet waits for none; where the IMU is
//    attached (GraphInputOptions::with_imu) the node waits for the agent's IMU to reach
//    its time in the same way;
//  - fixed-rate node at t (while UWB is silent, every 1 / fill_rate_hz after the agent's
//    last epoch, as BuildNodeInputs places them): the next epoch is known to come later
//    than t + step / 2 (it is closed, or the clock / the open epoch's last range is past
//    that), and VO has reached t (with no later epoch known yet: the last epoch + 1.5
//    steps, the batch path's condition for fixed-rate nodes after an agent's last epoch).
//    After vo_wait_s without VO there the node is skipped.
//  - inter-agent ranges go to the agent's first node at or after their time; ranges
//    before the agent's first node are unused (counted), as in the batch path;
//  - IMU samples (with_imu) go to the agent's first node at or after their time, those
//    before its first node to that one, as in the batch path; without with_imu they are
//    accepted and counted, and go nowhere. A sample at or before the agent's last node is
//    late (rejected, counted).
// Finish() ends the streams: open epochs close, nothing waits any more, and the fixed-rate
// nodes after each agent's last epoch follow the batch rule exactly.
//
// Differences to BuildNodeInputs (none in a time-ordered replay of a recording whose VO
// streams run on to the end without gaps longer than vo_wait_s; tests/graph/
// online_inputs_test.cpp checks the equality):
//  - VO late by more than vo_wait_s (a gap, a stream that stops before the UWB): the node
//    goes out with the VO up to then (batch: the interval reaches the sample after the gap,
//    usually a reset, i.e. no motion factor either way); fixed-rate nodes inside such a gap
//    are skipped (batch: kept, with no VO motion).
//  - Streams delivered with a skew (one stream behind the others by more than max_span_s
//    or a fixed-rate step): a range may start a new epoch where the batch path would have
//    joined it to the previous one; an epoch that is not after the agent's last node is
//    dropped and counted (late_epochs). The batch path sees none of this.
//  - A late or duplicated measurement (same time and key as one already pushed, or an
//    inter-agent range or IMU sample at or before the agent's last node) and a range to
//    an unknown anchor are rejected and counted (batch: the reader or BuildNodeInputs
//    throws).
//  - IMU samples more than the dead-reckoning horizon older than the clock while their
//    agent has no node to take them (a UWB silence without fixed-rate nodes) are dropped
//    and counted as unused, so that memory stays bounded (batch: its next node takes them,
//    and restarts its IMU states anyway).
//
// Trusted time and bounded work: a measurement more than max_ahead_s ahead of the clock
// is rejected and counted (ahead), not adopted, unless jump_confirmations of them in a row
// confirm the jump (every stream resumed later: a pause, a clock reset); fixed-rate nodes
// stop at the dead-reckoning horizon and never fill a VO gap (GraphInputOptions::
// horizon_s, as the batch path), a node past the horizon restarts its agent
// (NodeInput::restart); at most max_agents agents are tracked. Values outside the
// physical bounds (rovar/limits.hpp) are rejected as invalid.
//
// Push() and Pop() never throw on data; a rejected measurement returns false with the
// reason. Not thread-safe: one thread pushes and pops. Times are int64 ns; world frame, metres,
// radians.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/node_input.hpp"
#include "rovar/limits.hpp"
#include "rovar/recording.hpp"
#include "rovar/types.hpp"

namespace rovar::graph {

// The recording-level settings the node inputs need (meta.yaml's).
struct OnlineInputSettings {
  // The multilateration height when GraphInputOptions::multilateration leaves it unset, m.
  std::optional<double> tag_height_m;
  // DW1000 PRF for the rx power of a range that has cir_power and preamble_count but no
  // rx_power (as the uwb.csv reader derives it), MHz: 16 or 64.
  double prf_mhz = 64.0;
  // The VO / odometry rate when GraphInputOptions::vo leaves it unset (its gap rule), Hz.
  double vo_rate_hz = 0.0;
  // The UWB epoch rate (the epoch span rule, rf::EpochOptions), Hz; 0: unknown.
  double uwb_rate_hz = 0.0;

  static OnlineInputSettings FromMeta(const RecordingMeta& meta);
};

struct OnlineInputOptions {
  // How long a node waits for its agent's VO (and IMU, where it is attached) to reach its
  // time, on the measurement clock, s.
  double vo_wait_s = 0.25;
  // Largest range (UWB and inter-agent), m; as ReadOptions::max_range_m. Ranges must be > 0.
  double max_range_m = limits::kDefaultMaxRangeM;
  // A measurement more than this ahead of the clock is rejected (counted as ahead), not
  // adopted: one bad timestamp must not stop an agent or move every agent's clock. When
  // the streams really jump (a pause, a clock reset), jump_confirmations measurements in a
  // row, each within max_ahead_s of the first of them, confirm it and the clock moves.
  double max_ahead_s = 10.0;
  int jump_confirmations = 5;
  // Agents tracked at most; a measurement of a further agent is rejected (counted).
  int max_agents = 64;
  // Rejection messages kept in the report.
  int max_messages = 20;

  bool IsValid(std::string* error) const;
};

struct OnlineInputReport {
  GraphInputReport inputs;                 // the batch path's counts, for the nodes made so far
  int uwb = 0, vo = 0, imu = 0, peer = 0;  // measurements accepted
  // Rejected: time before the stream's last (late); same time and key again (duplicate);
  // a range to an anchor not in the anchor list; a non-finite or out-of-range value or a
  // bad id (invalid).
  int late = 0, duplicate = 0, unknown_anchor = 0, invalid = 0;
  // Far ahead of the clock (OnlineInputOptions::max_ahead_s); of a further agent than
  // max_agents.
  int ahead = 0, over_agent_cap = 0;
  int clock_jumps = 0;                // confirmed jumps of the clock (a pause, a clock reset)
  int late_epochs = 0;                // closed epochs not after the agent's last node (stream skew)
  int vo_timeouts = 0;                // nodes that went out before VO reached their time
  int imu_timeouts = 0;               // ... before the IMU (with_imu) reached their time
  int fill_skipped = 0;               // fixed-rate nodes given up for lack of VO
  std::vector<std::string> messages;  // the first max_messages rejection reasons

  int Rejected() const {
    return late + duplicate + unknown_anchor + invalid + ahead + over_agent_cap;
  }
};

class OnlineInputs {
 public:
  // Throws DataError when the options are invalid, the anchor list is empty or repeats an
  // id (the setup; data never throws afterwards).
  OnlineInputs(std::vector<Anchor> anchors,
               const OnlineInputSettings& settings,
               const GraphInputOptions& options = {},
               const OnlineInputOptions& online = {});
  ~OnlineInputs();
  OnlineInputs(const OnlineInputs&) = delete;
  OnlineInputs& operator=(const OnlineInputs&) = delete;

  // Each returns false (and the reason in *why) when the measurement is rejected. After
  // Finish() every push is rejected.
  bool Push(const UwbRange& range, std::string* why = nullptr);
  bool Push(const VoSample& sample, std::string* why = nullptr);
  bool Push(const ImuSample& sample, std::string* why = nullptr);
  bool Push(const InterAgentRange& range, std::string* why = nullptr);

  // The nodes completed since the last call, in time order (ties: agents in the order they
  // first appeared). Per agent the nodes come in increasing time; across agents a node
  // held for VO may come after another agent's later node.
  std::vector<NodeInput> Pop();

  // The end of every stream: closes the open epochs and releases every held node (Pop()
  // returns them).
  void Finish();

  // The latest measurement time pushed (accepted), ns; 0 before any.
  int64_t clock_ns() const { return clock_ns_; }
  const OnlineInputReport& report() const { return report_; }
  const std::vector<Anchor>& anchors() const { return anchors_.anchors; }

 private:
  struct AgentState;
  struct StreamOrder;
  // The agent's next fixed-rate node: emit it (at *t), skip to the one after, wait for
  // the streams, or none before the next epoch node.
  enum class Fill { kEmit, kSkip, kWait, kNone };

  AgentState& Agent(const std::string& id);
  bool Reject(int* counter, const std::string& message, std::string* why);
  // The checks every push shares: an agent over the cap, a time far ahead of the clock.
  bool Admit(const std::string& agent, int64_t t_ns, const std::string& what, std::string* why);
  // A measurement at t_ns (with key) in its stream's order: else rejected, late (before
  // the stream's last time) or a duplicate (its key again at that time).
  bool InOrder(const StreamOrder& order,
               int64_t t_ns,
               const std::string& key,
               const std::string& what,
               std::string* why);
  // A measurement for the agent's nodes after its last one: else rejected, late.
  bool AfterLastNode(const AgentState& agent,
                     int64_t t_ns,
                     const std::string& what,
                     std::string* why);
  // An accepted measurement at t_ns: the clock moves to it, complete nodes are released.
  bool Accept(int64_t t_ns);
  void CloseEpoch(AgentState* agent, rf::RangeEpoch epoch);
  void Advance();
  void Release(AgentState* agent);
  Fill NextFill(AgentState* agent, int64_t* t);
  // Whether the node at t waits for the agent's VO (vo) or IMU to reach t; past
  // vo_wait_s it does not, and the shortfall is counted.
  bool Waits(AgentState* agent, int64_t t, bool vo);
  void Emit(AgentState* agent, NodeInput node);
  void Trim(AgentState* agent);

  Recording anchors_;  // only the anchors: what rf::BuildAnchorReadings looks them up in
  GraphInputOptions options_;
  OnlineInputOptions online_;
  rf::MultilaterationOptions multilateration_;
  double prf_mhz_ = 64.0;
  int64_t vo_wait_ns_ = 0, fill_step_ns_ = 0, horizon_ns_ = 0, vo_gap_ns_ = 0;
  std::map<std::string, std::unique_ptr<AgentState>> agents_;
  std::vector<AgentState*> agent_order_;  // by first appearance
  int64_t clock_ns_ = 0;
  bool clock_set_ = false;
  int64_t max_ahead_ns_ = 0;
  int64_t jump_first_ns_ = 0;  // the first of the measurements ahead in a row
  int jump_count_ = 0;
  bool finished_ = false;
  std::vector<NodeInput> ready_;
  std::vector<int> ready_order_;  // agent index of each ready node
  OnlineInputReport report_;
};

}  // namespace rovar::graph
