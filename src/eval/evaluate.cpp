// Joint, segment-centre and segment-angle error of estimated poses against
// ground truth, frames matched by number (paper, section 4).
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/rotation.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

namespace kcgmm {

namespace {

constexpr double kRotationTolerance = 1e-3;
constexpr double kDegreesPerRadian = 180.0 / M_PI;

using FrameIndex = std::map<long, const PoseRecord*>;

FrameIndex index_frames(const std::vector<PoseRecord>& records, const EvalOptions& options, const std::string& name,
                        std::size_t& outside_range) {
  FrameIndex index;
  for (const PoseRecord& record : records) {
    if ((options.first_frame && record.frame < *options.first_frame) ||
        (options.last_frame && record.frame > *options.last_frame)) {
      ++outside_range;
      continue;
    }
    if (!index.emplace(record.frame, &record).second)
      throw InputError(name, "frame " + std::to_string(record.frame) + " appears more than once");
  }
  return index;
}

std::string count_frames(std::size_t n) { return std::to_string(n) + (n == 1 ? " frame" : " frames"); }

std::string describe_frames(const FrameIndex& index) {
  if (index.empty()) return "no frames";
  const long first = index.begin()->first, last = index.rbegin()->first;
  return count_frames(index.size()) + ", " + std::to_string(first) +
         (last == first ? std::string() : "–" + std::to_string(last));
}

std::string list_names(const std::set<std::string>& names) {
  if (names.empty()) return "none";
  constexpr std::size_t kShown = 12;
  std::string s;
  std::size_t shown = 0;
  for (const std::string& name : names) {
    if (shown == kShown) {
      s += ", … (" + std::to_string(names.size()) + " in all)";
      break;
    }
    if (shown++) s += ", ";
    s += name;
  }
  return s;
}

void require_finite(const Vec3& p, const std::string& side, long frame, const char* kind, const std::string& name) {
  if (!p.allFinite())
    throw InputError(side, "frame " + std::to_string(frame) + ": " + kind + " \"" + name + "\" is not finite");
}

Mat3 checked_rotation(const Mat3& R, const std::string& side, long frame, const std::string& segment) {
  if (!so3::is_rotation(R, kRotationTolerance))
    throw InputError(side, "frame " + std::to_string(frame) + ": segment \"" + segment +
                               "\" rotation is not a rotation matrix (tolerance " + std::to_string(kRotationTolerance) +
                               ")");
  return so3::project(R);
}

}  // namespace

std::string auto_reference_joint(const std::vector<PoseRecord>& truth, const std::vector<PoseRecord>& estimate) {
  const auto every_record_has_pelvis = [](const std::vector<PoseRecord>& records) {
    return std::all_of(records.begin(), records.end(),
                       [](const PoseRecord& r) { return r.joints.count("pelvis") > 0; });
  };
  return !truth.empty() && every_record_has_pelvis(truth) && every_record_has_pelvis(estimate) ? "pelvis" : "";
}

std::string EvalOptions::validate() const {
  if (!(std::isfinite(lost_threshold) && lost_threshold > 0))
    return "EvalOptions.lost_threshold must be a positive number of metres, got " + std::to_string(lost_threshold);
  if (skip < 0) return "EvalOptions.skip must be ≥ 0, got " + std::to_string(skip);
  if (first_frame && last_frame && *first_frame > *last_frame)
    return "EvalOptions.first_frame (" + std::to_string(*first_frame) + ") is after last_frame (" +
           std::to_string(*last_frame) + ")";
  return {};
}

EvalReport evaluate(const std::vector<PoseRecord>& truth, const std::vector<PoseRecord>& estimate,
                    const EvalOptions& options) {
  throw_if_invalid(options.validate());
  const std::string& truth_name = options.truth_name;
  const std::string& estimate_name = options.estimate_name;

  EvalReport report;
  const std::string reference =
      options.relative_to == "auto" ? auto_reference_joint(truth, estimate) : options.relative_to;
  report.relative_to = reference;
  report.lost_threshold = options.lost_threshold;
  FrameMatch& frames = report.frames;

  const FrameIndex truth_frames = index_frames(truth, options, truth_name, frames.outside_range);
  const FrameIndex estimate_frames = index_frames(estimate, options, estimate_name, frames.outside_range);
  frames.truth = truth_frames.size();
  frames.estimate = estimate_frames.size();

  std::vector<long> common;
  for (const auto& [frame, record] : truth_frames) {
    if (estimate_frames.count(frame)) common.push_back(frame);
    else frames.truth_only.push_back(frame);
  }
  for (const auto& [frame, record] : estimate_frames)
    if (!truth_frames.count(frame)) frames.estimate_only.push_back(frame);
  frames.common = common.size();
  if (common.empty())
    throw InputError(estimate_name, "no frame in common with " + truth_name + " (" + truth_name + ": " +
                                        describe_frames(truth_frames) + "; " + estimate_name + ": " +
                                        describe_frames(estimate_frames) + ")");
  frames.skipped = std::min(common.size(), static_cast<std::size_t>(options.skip));
  if (frames.skipped == common.size())
    throw InputError(estimate_name, "every frame in common with " + truth_name + " (" + count_frames(common.size()) +
                                        ") is skipped (skip = " + std::to_string(options.skip) + ")");

  // Samples, gathered frame by frame in ascending frame order.
  std::vector<double> joint_errors, relative_errors, center_errors, angle_errors;
  std::map<std::string, std::vector<double>> per_joint, per_center, per_angle;
  std::set<std::string> truth_joint_names, estimate_joint_names;

  for (std::size_t f = frames.skipped; f < common.size(); ++f) {
    const long frame = common[f];
    const PoseRecord& t = *truth_frames.at(frame);
    const PoseRecord& e = *estimate_frames.at(frame);
    for (const auto& [name, p] : t.joints) truth_joint_names.insert(name);
    for (const auto& [name, p] : e.joints) estimate_joint_names.insert(name);

    // Joint names on both sides (both maps are sorted: a merge walk).
    std::vector<std::pair<const Vec3*, const Vec3*>> pairs;
    std::vector<const std::string*> names;
    for (const auto& [name, p] : t.joints) {
      const auto it = e.joints.find(name);
      if (it == e.joints.end()) continue;
      require_finite(p, truth_name, frame, "joint", name);
      require_finite(it->second, estimate_name, frame, "joint", name);
      pairs.emplace_back(&p, &it->second);
      names.push_back(&name);
    }
    if (pairs.empty()) {
      frames.no_common_joints.push_back(frame);
      continue;
    }
    frames.evaluated.push_back(frame);

    double frame_sum = 0;
    for (std::size_t j = 0; j < pairs.size(); ++j) {
      const double error = (*pairs[j].first - *pairs[j].second).norm();
      joint_errors.push_back(error);
      per_joint[*names[j]].push_back(error);
      frame_sum += error;
    }
    report.per_frame_joint_error.push_back(frame_sum / static_cast<double>(pairs.size()));

    if (!reference.empty()) {
      const auto t_ref = t.joints.find(reference);
      const auto e_ref = e.joints.find(reference);
      if (t_ref == t.joints.end() || e_ref == e.joints.end())
        throw InputError(t_ref == t.joints.end() ? truth_name : estimate_name,
                         "frame " + std::to_string(frame) + " has no joint \"" + reference +
                             "\" (the reference joint for the relative error)");
      require_finite(t_ref->second, truth_name, frame, "joint", reference);
      require_finite(e_ref->second, estimate_name, frame, "joint", reference);
      for (std::size_t j = 0; j < pairs.size(); ++j) {
        if (*names[j] == reference) continue;
        relative_errors.push_back(((*pairs[j].first - t_ref->second) - (*pairs[j].second - e_ref->second)).norm());
      }
    }

    for (const auto& [name, ts] : t.segments) {
      const auto it = e.segments.find(name);
      if (it == e.segments.end()) continue;
      const SegmentRecord& es = it->second;
      require_finite(ts.center, truth_name, frame, "segment centre", name);
      require_finite(es.center, estimate_name, frame, "segment centre", name);
      const double center_error = (ts.center - es.center).norm();
      const double angle_error =
          kDegreesPerRadian * so3::geodesic_angle(checked_rotation(ts.rotation, truth_name, frame, name),
                                                  checked_rotation(es.rotation, estimate_name, frame, name));
      center_errors.push_back(center_error);
      angle_errors.push_back(angle_error);
      per_center[name].push_back(center_error);
      per_angle[name].push_back(angle_error);
    }
  }

  if (frames.evaluated.empty())
    throw InputError(estimate_name, "no joint in common with " + truth_name + " in the " +
                                        count_frames(common.size() - frames.skipped) + " in common (" + truth_name +
                                        " joints: " + list_names(truth_joint_names) + "; " + estimate_name +
                                        " joints: " + list_names(estimate_joint_names) + ")");

  report.joint_error = summarize(std::move(joint_errors));
  for (auto& [name, sample] : per_joint) report.per_joint[name] = summarize(std::move(sample));
  for (const std::string& name : truth_joint_names)
    if (!per_joint.count(name)) report.truth_only_joints.push_back(name);
  for (const std::string& name : estimate_joint_names)
    if (!per_joint.count(name)) report.estimate_only_joints.push_back(name);

  if (!reference.empty()) report.relative_joint_error = summarize(std::move(relative_errors));

  if (!center_errors.empty()) {
    report.center_error = summarize(std::move(center_errors));
    report.angle_error_deg = summarize(std::move(angle_errors));
    for (auto& [name, sample] : per_center)
      report.per_segment[name] = SegmentErrors{summarize(std::move(sample)), summarize(std::move(per_angle[name]))};
  }

  for (std::size_t f = 0; f < frames.evaluated.size(); ++f)
    if (report.per_frame_joint_error[f] > options.lost_threshold) report.lost_frames.push_back(frames.evaluated[f]);

  EvalReport::FlagAgreement flags;
  for (std::size_t f = 0; f < frames.evaluated.size(); ++f) {
    const PoseRecord& e = *estimate_frames.at(frames.evaluated[f]);
    if (!e.quality) continue;
    ++flags.frames;
    const bool truth_lost = report.per_frame_joint_error[f] > options.lost_threshold;
    const bool flagged = e.quality->lost;
    if (flagged) flags.flagged.push_back(frames.evaluated[f]);
    flags.true_positive += flagged && truth_lost;
    flags.false_positive += flagged && !truth_lost;
    flags.false_negative += !flagged && truth_lost;
    flags.true_negative += !flagged && !truth_lost;
  }
  if (flags.frames > 0) report.lost_flags = std::move(flags);
  return report;
}

std::optional<double> EvalReport::FlagAgreement::precision() const {
  if (true_positive + false_positive == 0) return std::nullopt;
  return double(true_positive) / double(true_positive + false_positive);
}

std::optional<double> EvalReport::FlagAgreement::recall() const {
  if (true_positive + false_negative == 0) return std::nullopt;
  return double(true_positive) / double(true_positive + false_negative);
}

}  // namespace kcgmm
