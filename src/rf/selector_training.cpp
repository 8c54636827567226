#include "rovar/rf/selector_training.hpp"

// Labelled samples for the anchor selector from a recording with GT.
//
// Epochs come from rf::GroupEpochs (a new epoch when the next range is more than
// epoch_window_s after the epoch's first or repeats an anchor; the epoch time is its
// last range's time). GT is linearly interpolated at the epoch time and at each range's
// time; an epoch outside the agent's GT span is skipped. With use_gt_motion the tag's
// motion within the epoch is taken from GT (offset_w = gt(t_range) - gt(t_epoch)), so a
// subset's error reflects its ranges, not the motion model. Every K-subset of the nearest
// max_anchors heard anchors is multilaterated (no initial guess: the linear start, as at
// run time) and the one with the lowest planar error to GT is the label. The tag height is
// meta.tag_height_m when known, else GT z when the GT carries z, else unknown (a 3-D fix
// where the anchors allow it). The tag lever arm (meta.p_b_tag) is ignored. With
// `annotate`, the readings get their context features (rf::AnnotateReadings) from a fix
// with every heard anchor under the same options and GT motion offsets.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "rf/selector_chain.hpp"
#include "rovar/error.hpp"
#include "rovar/rf/epochs.hpp"

namespace rovar::rf {
namespace {

// Linear interpolation of one agent's time-sorted GT at t_ns; nullopt outside its span.
// z is set only when both neighbours carry z.
std::optional<Eigen::Vector3d> InterpolateGt(const std::vector<const GtSample*>& gt,
                                             int64_t t_ns,
                                             bool* has_z) {
  if (gt.empty() || t_ns < gt.front()->t_ns || t_ns > gt.back()->t_ns) return std::nullopt;
  auto it = std::lower_bound(gt.begin(), gt.end(), t_ns,
                             [](const GtSample* g, int64_t t) { return g->t_ns < t; });
  const GtSample& b = **it;
  const GtSample& a = it == gt.begin() ? b : **(it - 1);
  const double span = static_cast<double>(b.t_ns - a.t_ns);
  const double w = span > 0.0 ? static_cast<double>(t_ns - a.t_ns) / span : 1.0;
  Eigen::Vector3d p(a.x + w * (b.x - a.x), a.y + w * (b.y - a.y), 0.0);
  *has_z = a.z.has_value() && b.z.has_value();
  if (*has_z) p.z() = *a.z + w * (*b.z - *a.z);
  return p;
}

// Calls visit(subset) for every k-subset of `items` (lexicographic order).
template <typename Visit>
void ForEachSubset(const std::vector<int>& items, int k, Visit visit) {
  const int n = static_cast<int>(items.size());
  if (k > n) return;
  std::vector<int> idx(k);
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<int> subset(k);
  while (true) {
    for (int i = 0; i < k; ++i) subset[i] = items[idx[i]];
    visit(subset);
    int i = k - 1;
    while (i >= 0 && idx[i] == n - k + i) --i;
    if (i < 0) return;
    ++idx[i];
    for (int j = i + 1; j < k; ++j) idx[j] = idx[j - 1] + 1;
  }
}

double PlanarError(const MultilaterationResult& fix, const Eigen::Vector3d& gt) {
  return std::hypot(fix.p_w_tag.x() - gt.x(), fix.p_w_tag.y() - gt.y());
}

}  // namespace

bool SelectorLabelOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  std::string lateration_error;
  if (k < 1 || k > 16) {
    why << "k must be 1..16, got " << k;
  } else if (!std::isfinite(epoch_window_s) || epoch_window_s <= 0.0 || epoch_window_s > 10.0) {
    why << "epoch_window_s must be in (0, 10], got " << epoch_window_s;
  } else if (max_anchors < k || max_anchors > 16) {
    why << "max_anchors must be k.." << 16 << ", got " << max_anchors;
  } else if (!lateration.IsValid(&lateration_error)) {
    why << "lateration: " << lateration_error;
  }
  const std::string message = why.str();
  if (error != nullptr) *error = message;
  return message.empty();
}

std::vector<SelectorSample> BuildSelectorSamples(const Recording& recording,
                                                 const SelectorLabelOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError("", 0, 0, "selector label options", error);
  std::map<std::string, std::vector<const GtSample*>> gt_by_agent;
  for (const GtSample& g : recording.gt) gt_by_agent[g.agent].push_back(&g);
  for (auto& [agent, gt] : gt_by_agent) {
    std::stable_sort(gt.begin(), gt.end(),
                     [](const GtSample* a, const GtSample* b) { return a->t_ns < b->t_ns; });
  }

  EpochOptions epoch_options;
  epoch_options.max_span_s = options.epoch_window_s;
  epoch_options.propagation = MotionPropagation::kNone;

  std::vector<SelectorSample> samples;
  for (const std::string& agent : recording.Agents()) {
    if (!options.agent.empty() && agent != options.agent) continue;
    const std::vector<const GtSample*>& gt = gt_by_agent[agent];
    if (gt.size() < 2) continue;
    for (const RangeEpoch& epoch : GroupEpochs(recording, agent, epoch_options)) {
      if (static_cast<int>(epoch.ranges.size()) < options.k) continue;
      bool gt_has_z = false;
      const std::optional<Eigen::Vector3d> p_gt = InterpolateGt(gt, epoch.t_ns, &gt_has_z);
      if (!p_gt) continue;

      SelectorSample sample;
      sample.t_ns = epoch.t_ns;
      sample.agent = agent;
      for (const UwbRange& r : epoch.ranges) {
        const Anchor* anchor = recording.FindAnchor(r.anchor);
        if (anchor == nullptr) {
          throw DataError("uwb.csv", 0, 0, "anchor", "unknown anchor '" + r.anchor + "'");
        }
        AnchorReading reading;
        reading.range.anchor = r.anchor;
        reading.range.p_w_anchor = anchor->p_w_anchor;
        reading.range.range_m = r.range_m;
        bool has_z = false;
        const std::optional<Eigen::Vector3d> p_at_range =
            options.use_gt_motion ? InterpolateGt(gt, r.t_ns, &has_z) : std::nullopt;
        if (p_at_range) {
          reading.range.offset_w = *p_at_range - *p_gt;
          if (!has_z || !gt_has_z) reading.range.offset_w.z() = 0.0;
        }
        reading.rx_power_dbm = r.rx_power_dbm;
        reading.fp_power_dbm = r.fp_power_dbm;
        sample.readings.push_back(reading);
      }

      MultilaterationOptions lateration = options.lateration;
      if (recording.meta.tag_height_m) {
        lateration.tag_height_m = recording.meta.tag_height_m;
      } else if (gt_has_z) {
        lateration.tag_height_m = p_gt->z();
      } else {
        lateration.tag_height_m.reset();
      }
      sample.tag_height_m = lateration.tag_height_m;
      sample.p_w_gt = *p_gt;
      if (lateration.tag_height_m) sample.p_w_gt.z() = *lateration.tag_height_m;

      if (options.annotate) AnnotateReadings(&sample.readings, lateration, options.wall_map);

      std::vector<int> candidates = selector::SlotOrder(sample.readings, options.max_anchors);
      double best_error = std::numeric_limits<double>::infinity();
      std::vector<RangeObs> ranges;
      ForEachSubset(candidates, options.k, [&](const std::vector<int>& subset) {
        ranges.clear();
        for (int i : subset) ranges.push_back(sample.readings[i].range);
        const MultilaterationResult fix = Multilaterate(ranges, lateration);
        if (!fix.ok()) return;
        const double e = PlanarError(fix, *p_gt);
        if (std::isfinite(e) && e < best_error) {
          best_error = e;
          sample.best_subset = subset;
        }
      });
      if (sample.best_subset.empty()) continue;
      std::sort(sample.best_subset.begin(), sample.best_subset.end());
      sample.best_error_m = best_error;

      ranges.clear();
      for (const AnchorReading& r : sample.readings) ranges.push_back(r.range);
      const MultilaterationResult all = Multilaterate(ranges, lateration);
      sample.all_error_m =
          all.ok() ? PlanarError(all, *p_gt) : std::numeric_limits<double>::quiet_NaN();
      samples.push_back(std::move(sample));
    }
  }
  return samples;
}

SelectionAccuracyReport SelectionAccuracy(const AnchorSelector& selector,
                                          const std::vector<SelectorSample>& samples) {
  std::vector<const SelectorSample*> pointers;
  pointers.reserve(samples.size());
  for (const SelectorSample& s : samples) pointers.push_back(&s);
  return selector::Accuracy(
      pointers, [&](const std::vector<AnchorReading>& r) { return selector.Select(r); });
}

}  // namespace rovar::rf
