// Sequence tracking: the paper's warm start (each frame from the last estimate),
// optionally moved on by motion prediction; every frame's quality measured.
#include <kcgmm/core/auto_init.hpp>
#include "fit/em_workspace.hpp"
#include "fit/point_order.hpp"
#include "track/recovery.hpp"
#include "track/tracked_objective.hpp"

#include <cmath>

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/stream.hpp>
#include <kcgmm/core/track.hpp>

#include <chrono>
#include <functional>
#include <map>
#include <optional>

namespace kcgmm {

std::string RecoveryOptions::validate() const {
  if (!(drop_per_point > 0)) return "recovery drop_per_point must be > 0";
  if (window < 1) return "recovery window must be >= 1";
  if (check_every < 0) return "recovery check_every must be >= 0";
  if (lookahead < 0) return "recovery lookahead must be >= 0";
  if (lost_every < 0) return "recovery lost_every must be >= 0";
  if (hull_every < 0) return "recovery hull_every must be >= 0";

  if (!(min_gain_per_point >= 0)) return "recovery min_gain_per_point must be >= 0";
  for (double t : turns_deg)
    if (!std::isfinite(t) || t == 0 || std::abs(t) >= 180)
      return "recovery turns must be in (-180, 180) degrees, not 0";

  return {};
}

std::string LimbSearchOptions::validate() const {
  for (double t : twists_deg)
    if (!std::isfinite(t) || t == 0 || std::abs(t) > 180)
      return "limb search twists must be in [-180, 180] degrees, not 0";
  if (!(min_support >= 0 && min_support <= 1)) return "limb search min_support must be in [0, 1]";
  if (!(min_unexplained >= 0) || !std::isfinite(min_unexplained))
    return "limb search min_unexplained must be a finite number >= 0 (0: off)";
  if (every < 1) return "limb search every must be >= 1 frame";
  if (!(min_gain_per_point >= 0)) return "limb search min_gain_per_point must be >= 0";
  if (!(min_gain_with_images >= 0 && min_gain_with_images <= min_gain_per_point))
    return "limb search min_gain_with_images must be in [0, min_gain_per_point]";
  return {};
}

std::string TrackOptions::validate() const {
  if (!std::isfinite(frame_rate) || frame_rate < 0) return "frame rate must be > 0 Hz, or 0 for unknown";
  if (std::string why = em.validate(); !why.empty()) return why;
  if (std::string why = recovery.validate(); !why.empty()) return why;
  if (std::string why = limb_search.validate(); !why.empty()) return why;
  if (!(motion_prediction >= 0 && motion_prediction <= 2))
    return "motion_prediction must be in [0, 2] (1: constant velocity, 0: off)";
  if (std::string why = lost_rule.validate(); !why.empty()) return "lost rule: " + why;
  return {};
}

Pose predict_pose(const Pose& previous, const Pose& current, double gain) {
  Pose p = current;
  if (gain == 0 || previous.components.size() != current.components.size()) return p;
  for (std::size_t i = 0; i < p.components.size(); ++i) {
    const ComponentState& a = previous.components[i];
    const ComponentState& b = current.components[i];
    p.components[i].mu = b.mu + gain * (b.mu - a.mu);
    p.components[i].R = so3::project(so3::exp(gain * so3::log(b.R * a.R.transpose())) * b.R);
  }
  return p;
}

namespace {

// A frame the parameter test stopped and the lost rule flags, fitted on from
// where it stopped by the objective test alone (TrackOptions::full_fit_when_lost):
// `report` becomes the whole fit's, its iterations and E-steps summed.
void fit_on(const Model& model, const PointSet& points, Pose& pose, const EmOptions& em, EmWorkspace& workspace,
            EmReport& report) {
  EmOptions full = em;
  full.parameter_tolerance = 0;
  full.max_iterations = em.max_iterations - report.iterations;
  EmReport more = fit(model, points, pose, full, workspace);
  more.iterations += report.iterations;
  more.e_steps += report.e_steps;
  more.accelerations += report.accelerations;
  more.seconds += report.seconds;
  report.objective_history.pop_back();  // F at the stop: the second fit's F_0
  report.objective_history.insert(report.objective_history.end(), more.objective_history.begin(),
                                  more.objective_history.end());
  more.objective_history = std::move(report.objective_history);
  // The first fit's warnings on the state it stopped in (a segment with almost
  // no points) are the second's to give: only the events stay (a non-finite step).
  std::erase_if(report.warnings,
                [](const std::string& w) { return w.rfind("segment '", 0) == 0 || w.rfind("not converged", 0) == 0; });
  report.warnings.insert(report.warnings.end(), more.warnings.begin(), more.warnings.end());
  more.warnings = std::move(report.warnings);
  report = std::move(more);
}

// The whole hypothesis search of auto_init.hpp (the model as it is, no
// rescaling) on the frames from `index`: where the first frame's search replaced
// the init's fit by a look-alike (the init is not the body's), and on a long
// flagged stretch (RecoveryOptions::hull_every). Its choice replaces `pose`
// when, tracked over the motion frames, it beats `pose` tracked over the same
// frames by the recovery's margin per point (min_gain_per_point, the margin
// every other search's start must clear). Returns whether it did.
bool hull_search(const Model& model, const FrameSource& frames, std::size_t index, const PointSet& points,
                 const TrackOptions& options, Pose& pose, FrameResult& result) {
  AutoInitOptions search;
  search.em = options.em;
  search.scale_lengths = false;
  AutoInit found = auto_initialize(model, frames, index, search);
  std::vector<PointSet> motion;  // the frames auto_initialize tracked its choice over
  std::size_t tracked_points = 0;
  for (std::size_t k = index; k < frames.size() && motion.size() < static_cast<std::size_t>(search.motion_frames);
       ++k) {
    PointSet f = k == index ? points : frames.load(k);
    if (f.empty()) continue;
    tracked_points += f.size();
    motion.push_back(std::move(f));
  }
  const double recovered = detail::tracked_objective(model, motion, pose, options.em);
  const double margin = options.recovery.min_gain_per_point * static_cast<double>(tracked_points);
  if (!(found.report.motion_objective_chosen > recovered + margin)) return false;
  pose = found.pose;
  result.report = fit(model, points, pose, options.em);
  result.recovery = "hull search: " + found.report.chosen.name;
  result.quality = fit_quality(model, points, pose, result.report, options.lost_rule);
  return true;
}

// What the loop carries from one frame to the next besides the summary.
struct Carry {
  explicit Carry(const RecoveryOptions& recovery, const Pose& start)
      : pose(start), last_good(start), monitor(recovery) {}
  Pose pose;                   // the last estimate (the start before the first frame)
  Pose previous;               // the estimate before `pose`
  bool have_previous = false;  // `previous` and `pose` are consecutive trusted estimates
  int flagged_run = 0;         // the flagged records just before this frame (RecoveryOptions::hull_every)
  bool last_trusted = false;   // `pose` is the fitted, not lost, estimate of the last frame
  bool last_flagged = false;   // the lost rule flagged the last frame (empty ones included)
  Pose last_good;
  detail::RecoveryMonitor monitor;
};

// The carry after the records of an earlier run (TrackStart::done), replayed
// with the loop's own rules below: an empty frame breaks the chain; the
// monitor's drop test is recomputed from the recorded objective (a frame it
// flagged and the search left as it was is not a good pose), a recovered
// frame searched and good.
void replay(const Model& model, const TrackStart& start, const TrackOptions& options, Carry& c) {
  if (start.done.empty()) return;
  const long first = long(options.first_frame) - long(start.done.size());
  std::optional<std::size_t> good;  // the record of the last good pose
  for (std::size_t n = 0; n < start.done.size(); ++n) {
    const PoseRecord& r = start.done[n];
    if (r.frame != first + long(n))
      throw OptionError("track: continuing after " + std::to_string(start.done.size()) + " records needs frames " +
                        std::to_string(first) + ".." + std::to_string(options.first_frame - 1) + " in order; record " +
                        std::to_string(n + 1) + " is frame " + std::to_string(r.frame));
    const bool lost = r.quality && r.quality->lost;
    c.flagged_run = lost ? c.flagged_run + 1 : 0;
    if (r.empty) {
      c.have_previous = c.last_trusted = false;
      c.last_flagged = lost;
      continue;
    }
    if (!r.objective || !r.points || *r.points <= 0)
      throw InputError(start.file, "frame " + std::to_string(r.frame) +
                                       ": a tracked record without \"objective\" and \"points\" cannot be continued");
    const double per_point = *r.objective / double(*r.points);
    // (A recovered record's quality and objective are the recovered pose's; it
    // was searched and is good whatever its first fit gave.)
    const bool bad = options.recovery.enabled &&
                     (c.monitor.needs_recovery(per_point) || (options.recovery.on_lost && lost && !c.last_flagged));
    // Whether the frame's search counted for the schedule, as track() decides:
    // a recovery search, or a limb search due by LimbSearchOptions::every.
    bool searched = bad || (options.recovery.enabled && c.monitor.search_due(lost));
    std::vector<SegmentSupport> support(model.segments.size());
    if (r.quality)
      for (int i = 0; i < model.num_segments(); ++i)
        if (const auto it = r.quality->support.find(model.segments[i].name); it != r.quality->support.end())
          support[i] = it->second;
    if (!searched && c.monitor.limb_search_due(options.limb_search.every)) {
      searched = r.recovered || r.searched;
      // Records without "searched": the limb search from the record's support.
      if (!searched && r.quality) searched = !detail::limbs_due(model, options, c.monitor, support).empty();
    }
    c.monitor.accept(per_point, searched, detail::unsupported_limbs(model, options, support));
    if (!bad || r.recovered) {
      good = n;
    }
    c.previous = std::move(c.pose);
    c.pose = pose_from_record(model, r, start.file);
    c.have_previous = c.last_trusted && !lost;
    c.last_trusted = !lost;
    c.last_flagged = lost;
  }
  // An empty last record carried the pose before it: its segments hold it.
  c.pose = pose_from_record(model, start.done.back(), start.file);
  if (good) c.last_good = pose_from_record(model, start.done[*good], start.file);
}

// Each frame read once, in Z-order (point_order.hpp): the frames a search read
// for its look-ahead are kept until the loop reaches them.
class ReadAhead {
 public:
  explicit ReadAhead(const FrameSource& frames) : frames_(frames) {}

  // Frame `index` for a look-ahead: read (or found) and kept.
  const PointSet& ahead(std::size_t index) {
    auto it = kept_.find(index);
    if (it == kept_.end()) it = kept_.emplace(index, read(index)).first;
    return it->second;
  }

  // Frame `index` for the loop: the kept one or read now; the frames before it
  // are dropped.
  PointSet next(std::size_t index) {
    kept_.erase(kept_.begin(), kept_.lower_bound(index));
    if (auto it = kept_.find(index); it != kept_.end()) {
      PointSet p = std::move(it->second);
      kept_.erase(it);
      return p;
    }
    return read(index);
  }

 private:
  PointSet read(std::size_t index) const {
    PointSet p = frames_.load(index);
    order_by_locality(p);
    return p;
  }

  const FrameSource& frames_;
  std::map<std::size_t, PointSet> kept_;
};

}  // namespace

TrackSummary track(const Model& model, const FrameSource& frames, const TrackStart& start, const TrackOptions& options,
                   const FrameCallback& on_frame, const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("track options: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  TrackSummary summary;
  const std::size_t total = frames.size();
  if (options.first_frame >= total)
    throw OptionError("track options: first_frame " + std::to_string(options.first_frame) +
                      " is past the last frame (" + std::to_string(total) + " frame" + (total == 1 ? "" : "s") +
                      ", numbered from 0): nothing to track");
  if (start.done.size() > options.first_frame)
    throw OptionError("track: continuing after " + std::to_string(start.done.size()) + " records, but first_frame is " +
                      std::to_string(options.first_frame));
  const std::size_t first = options.first_frame;
  const std::size_t count = options.max_frames > 0 ? std::min(options.max_frames, total - first) : total - first;
  Carry c(options.recovery, start.pose);
  replay(model, start, options, c);
  Pose& pose = c.pose;
  Pose& previous = c.previous;
  bool& have_previous = c.have_previous;
  bool& last_trusted = c.last_trusted;
  Pose& last_good = c.last_good;
  detail::RecoveryMonitor& monitor = c.monitor;
  double objective_sum = 0, iteration_sum = 0, e_step_sum = 0;
  std::size_t fitted = 0;
  EmWorkspace workspace(model);  // the M-steps' structures, built once for the whole run
  ReadAhead reader(frames);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t index = first + k;
    FrameResult result;
    result.index = index;
    result.name = frames.name(index);
    const PointSet points = reader.next(index);
    result.num_points = points.size();
    if (points.empty()) {
      result.empty = true;
      result.pose = pose;
      result.report.warnings.push_back("empty frame (no voxels): previous pose carried forward");
      result.quality = fit_quality(model, points, pose, result.report, options.lost_rule);
      have_previous = last_trusted = false;
      ++summary.empty_frames;
    } else {
      const Pose last = pose;
      if (have_previous && options.motion_prediction > 0) {
        pose = predict_pose(previous, pose, options.motion_prediction);
        result.predicted = true;
      }
      result.report = fit(model, points, pose, options.em, workspace);
      result.quality = fit_quality(model, points, pose, result.report, options.lost_rule);
      if (options.full_fit_when_lost && result.quality.lost && options.em.parameter_tolerance > 0 &&
          result.report.converged && result.report.iterations < options.em.max_iterations) {
        fit_on(model, points, pose, options.em, workspace, result.report);
        result.quality = fit_quality(model, points, pose, result.report, options.lost_rule);
      }
      const double n = static_cast<double>(points.size());
      const bool bad =
          options.recovery.enabled && (monitor.needs_recovery(result.report.objective / n) ||
                                       (options.recovery.on_lost && result.quality.lost && !c.last_flagged));
      const bool search = bad || (options.recovery.enabled && monitor.search_due(result.quality.lost));
      const detail::SearchPlan limbs = search ? detail::SearchPlan{}
                                              : detail::limb_search_plan(model, options, monitor, points, pose,
                                                                         result.quality.support, result.quality.limit);
      if (search || !limbs.empty()) {
        ++summary.searches;
        result.searched = true;
        // The next non-empty frames, past the range's end too: a record does not
        // depend on where the range ends (--count, a resumed run's check of its
        // last record, a batch's chunks).
        std::vector<PointSet> lookahead;
        for (std::size_t j = index + 1;
             j < total && lookahead.size() < static_cast<std::size_t>(options.recovery.lookahead); ++j)
          try {
            if (const PointSet& p = reader.ahead(j); !p.empty()) lookahead.push_back(p);
          } catch (const InputError&) {
            break;  // reported when the loop reaches that frame, after this one is handed out
          }
        // A limb start past the lower margin only is kept when the frame's
        // images agree better with it than with the estimate (LimbSearchOptions).
        std::optional<double> agreement_now;
        std::function<bool(const Pose&)> agrees;
        if (!search && options.image_agreement)
          agrees = [&](const Pose& start) {
            if (!agreement_now) agreement_now = options.image_agreement(index, pose);
            return options.image_agreement(index, start) > *agreement_now;
          };
        if (auto r = detail::recover(model, points, last_good, pose, result.report, options.em, lookahead,
                                     search ? detail::recovery_plan(options) : limbs, 3, agrees)) {
          pose = std::move(r->pose);
          result.report = std::move(r->report);
          result.recovered = true;
          result.recovery = std::move(r->from);
          result.quality = fit_quality(model, points, pose, result.report, options.lost_rule);
          ++summary.recovered_frames;
          if (search && monitor.first_frame() && options.recovery.hull_search && supports_auto_init(model))
            hull_search(model, frames, index, points, options, pose, result);
        }
      }
      // A flagged stretch: the body searched for on the hull at its
      // hull_every-th frame in a row, and every hull_every after (RecoveryOptions::hull_every).
      if (options.recovery.enabled && options.recovery.hull_every > 0 && result.quality.lost &&
          (c.flagged_run + 1) % options.recovery.hull_every == 0 && supports_auto_init(model)) {
        if (hull_search(model, frames, index, points, options, pose, result)) {
          if (!result.recovered) ++summary.recovered_frames;
          result.recovered = true;
        }
        result.searched = true;
      }
      // The schedule (LimbSearchOptions::every) counts the recovery's searches
      // and the limb searches it made due; a limb searched as it loses its
      // support, or a joint brought into range, leaves it as it was.
      monitor.accept(result.report.objective / n,
                     search || (!limbs.empty() && monitor.limb_search_due(options.limb_search.every)),
                     detail::unsupported_limbs(model, options, result.quality.support));
      if (!bad || result.recovered) last_good = pose;  // a bad frame left as it is is not good
      result.pose = pose;
      previous = last;
      have_previous = last_trusted && !result.quality.lost;
      last_trusted = !result.quality.lost;
      objective_sum += result.report.objective;
      iteration_sum += result.report.iterations;
      e_step_sum += result.report.e_steps;
      ++fitted;
    }
    c.last_flagged = result.quality.lost;
    c.flagged_run = result.quality.lost ? c.flagged_run + 1 : 0;
    if (result.quality.lost) ++summary.lost_frames;
    summary.warnings += result.report.warnings.size();
    ++summary.frames;
    on_frame(result);
    if (progress) progress(k + 1, count);
  }
  if (fitted > 0) {
    summary.mean_objective = objective_sum / fitted;
    summary.mean_iterations = iteration_sum / fitted;
    summary.mean_e_steps = e_step_sum / fitted;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

TrackSummary track_to_file(const Model& model, const FrameSource& frames, const TrackStart& start,
                           const TrackOptions& options, const std::string& out_path, const FrameCallback& on_frame,
                           const ProgressCallback& progress, bool append, PoseStream* stream) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("track options: " + why);
  PoseWriter writer(out_path, append ? PoseWriter::Mode::append : PoseWriter::Mode::overwrite);
  return track(
      model, frames, start, options,
      [&](const FrameResult& r) {
        PoseRecord record = make_record(model, r, static_cast<long>(r.index), options.joint_convention);
        if (options.frame_rate > 0) record.time = static_cast<double>(r.index) / options.frame_rate;
        const std::string line = writer.write(record);
        if (stream) stream->send(line);
        if (on_frame) on_frame(r);
      },
      progress);
}

}  // namespace kcgmm
