// EvalReport as a readable table (cm, degrees) and as JSON (m, degrees).
#include <kcgmm/core/eval.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <string>

namespace kcgmm {

namespace {

constexpr double kCentimetres = 100.0;

std::string printf_string(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string printf_string(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  if (n < 0) return {};
  return std::string(buffer, static_cast<std::size_t>(std::min<int>(n, sizeof buffer - 1)));
}

// Ascending frame numbers as runs: "3, 7–12, 20".
std::string frame_runs(const std::vector<long>& frames) {
  if (frames.empty()) return "none";
  constexpr std::size_t kMaxRuns = 24;
  std::string s;
  std::size_t runs = 0;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (runs == kMaxRuns) {
      s += ", …";
      break;
    }
    if (runs++) s += ", ";
    s += std::to_string(frames[i]);
    if (j > i) s += "–" + std::to_string(frames[j]);
    i = j + 1;
  }
  return s;
}

std::string name_list(const std::vector<std::string>& names) {
  if (names.empty()) return "none";
  std::string s;
  for (const std::string& name : names) s += (s.empty() ? "" : ", ") + name;
  return s;
}

constexpr int kLabelWidth = 28;

std::string stats_header(const std::string& title) {
  return printf_string("%-*s %8s %8s %8s %8s %8s %8s %8s\n", kLabelWidth, title.c_str(), "mean", "RMS", "median",
                       "mode", "95th", "max", "count");
}

std::string stats_row(const std::string& label, const Statistics& s, double scale) {
  if (s.count == 0) return printf_string("%-*s %8s\n", kLabelWidth, label.c_str(), "(no samples)");
  return printf_string("%-*s %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8zu\n", kLabelWidth, label.c_str(), s.mean * scale,
                       s.rms * scale, s.median * scale, s.mode * scale, s.p95 * scale, s.max * scale, s.count);
}

nlohmann::ordered_json stats_json(const Statistics& s) {
  if (s.count == 0) return nullptr;
  return {{"mean", s.mean}, {"rms", s.rms}, {"median", s.median}, {"mode", s.mode},
          {"p95", s.p95},   {"max", s.max}, {"count", s.count}};
}

nlohmann::ordered_json stats_json(const std::optional<Statistics>& s) {
  return s ? stats_json(*s) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string format_table(const EvalReport& r) {
  const FrameMatch& f = r.frames;
  std::string out;
  out += printf_string("frames: %zu evaluated (truth %zu, estimate %zu, in common %zu, skipped %zu", f.evaluated.size(),
                       f.truth, f.estimate, f.common, f.skipped);
  if (f.outside_range) out += printf_string(", %zu records outside the frame range", f.outside_range);
  out += ")\n";
  if (!f.evaluated.empty()) out += "  evaluated: " + frame_runs(f.evaluated) + "\n";
  if (!f.truth_only.empty())
    out += printf_string("  in truth only (%zu): ", f.truth_only.size()) + frame_runs(f.truth_only) + "\n";
  if (!f.estimate_only.empty())
    out += printf_string("  in estimate only (%zu): ", f.estimate_only.size()) + frame_runs(f.estimate_only) + "\n";
  if (!f.no_common_joints.empty())
    out += printf_string("  in common but no joint in common (%zu): ", f.no_common_joints.size()) +
           frame_runs(f.no_common_joints) + "\n";
  out += printf_string("joints: %zu evaluated", r.per_joint.size());
  if (!r.truth_only_joints.empty()) out += "; in truth only: " + name_list(r.truth_only_joints);
  if (!r.estimate_only_joints.empty()) out += "; in estimate only: " + name_list(r.estimate_only_joints);
  out += "\n";
  out += printf_string("segments: %zu evaluated%s\n", r.per_segment.size(),
                       r.per_segment.empty() ? " (none on both sides: no centre or angle error)" : "");
  out += "\n";

  out += stats_header("overall");
  out += stats_row("joint error (cm)", r.joint_error, kCentimetres);
  if (r.relative_joint_error)
    out += stats_row("joint error rel. " + r.relative_to + " (cm)", *r.relative_joint_error, kCentimetres);
  if (r.center_error) out += stats_row("centre error (cm)", *r.center_error, kCentimetres);
  if (r.angle_error_deg) out += stats_row("angle error (deg)", *r.angle_error_deg, 1.0);
  out += printf_string("\nlost frames (mean joint error > %.1f cm): %zu of %zu", r.lost_threshold * kCentimetres,
                       r.lost_frames.size(), f.evaluated.size());
  if (!r.lost_frames.empty()) out += ": " + frame_runs(r.lost_frames);
  out += "\n";
  if (r.lost_flags) {
    const auto& g = *r.lost_flags;
    const auto share = [](std::optional<double> v) { return v ? printf_string("%.3f", *v) : std::string("n/a"); };
    out += printf_string(
        "tracker's lost flags: %zu of %zu frames flagged; against truth-lost: %zu true positive, "
        "%zu false positive, %zu false negative, %zu true negative; precision %s, recall %s\n",
        g.flagged.size(), g.frames, g.true_positive, g.false_positive, g.false_negative, g.true_negative,
        share(g.precision()).c_str(), share(g.recall()).c_str());
    if (!g.flagged.empty()) out += "flagged frames: " + frame_runs(g.flagged) + "\n";
  }

  out += "\n" + stats_header("per joint (cm)");
  for (const auto& [name, s] : r.per_joint) out += stats_row("  " + name, s, kCentimetres);
  if (!r.per_segment.empty()) {
    out += "\n" + stats_header("per segment: centre (cm)");
    for (const auto& [name, s] : r.per_segment) out += stats_row("  " + name, s.center_error, kCentimetres);
    out += "\n" + stats_header("per segment: angle (deg)");
    for (const auto& [name, s] : r.per_segment) out += stats_row("  " + name, s.angle_error_deg, 1.0);
  }

  if (r.relative_joint_error) {
    const Statistics& rel = *r.relative_joint_error;
    const Statistics& abs = r.joint_error;
    const std::string frames = f.evaluated.empty()
                                   ? std::string("-")
                                   : std::to_string(f.evaluated.front()) + "-" + std::to_string(f.evaluated.back());
    out += "\nHumanEva-style joint position error (cm); Rel. is relative to " + r.relative_to + "\n";
    out += printf_string("%-16s %26s   %26s\n", "", "Rel. 3D error", "Abs. 3D error");
    out += printf_string("%-16s %8s %8s %8s   %8s %8s %8s\n", "frames", "mean", "RMS", "95th", "mean", "RMS", "95th");
    out += printf_string("%-16s %8.1f %8.1f %8.1f   %8.1f %8.1f %8.1f\n", frames.c_str(), rel.mean * kCentimetres,
                         rel.rms * kCentimetres, rel.p95 * kCentimetres, abs.mean * kCentimetres,
                         abs.rms * kCentimetres, abs.p95 * kCentimetres);
  }
  return out;
}

std::string to_json(const EvalReport& r) {
  using nlohmann::ordered_json;
  const FrameMatch& f = r.frames;
  ordered_json j;
  j["joint_error"] = stats_json(r.joint_error);
  j["center_error"] = stats_json(r.center_error);
  j["angle_error_deg"] = stats_json(r.angle_error_deg);
  j["frames"] = {{"truth", f.truth},
                 {"estimate", f.estimate},
                 {"outside_range", f.outside_range},
                 {"common", f.common},
                 {"skipped", f.skipped},
                 {"evaluated", f.evaluated.size()},
                 {"truth_only", f.truth_only.size()},
                 {"estimate_only", f.estimate_only.size()},
                 {"no_common_joints", f.no_common_joints.size()},
                 {"truth_only_list", f.truth_only},
                 {"estimate_only_list", f.estimate_only},
                 {"no_common_joints_list", f.no_common_joints},
                 {"evaluated_list", f.evaluated}};
  ordered_json per_joint = ordered_json::object();
  for (const auto& [name, s] : r.per_joint) per_joint[name] = stats_json(s);
  j["per_joint"] = std::move(per_joint);
  ordered_json per_segment = ordered_json::object();
  for (const auto& [name, s] : r.per_segment)
    per_segment[name] = {{"center_error", stats_json(s.center_error)},
                         {"angle_error_deg", stats_json(s.angle_error_deg)}};
  j["per_segment"] = std::move(per_segment);
  j["lost_frames"] = r.lost_frames.size();
  j["lost_frame_list"] = r.lost_frames;
  j["per_frame_joint_error"] = r.per_frame_joint_error;
  if (r.relative_joint_error) j["relative_joint_error"] = stats_json(*r.relative_joint_error);
  if (r.lost_flags) {
    const auto& g = *r.lost_flags;
    const auto optional_number = [](std::optional<double> v) { return v ? ordered_json(*v) : ordered_json(nullptr); };
    j["lost_flags"] = {{"frames", g.frames},
                       {"true_positive", g.true_positive},
                       {"false_positive", g.false_positive},
                       {"false_negative", g.false_negative},
                       {"true_negative", g.true_negative},
                       {"precision", optional_number(g.precision())},
                       {"recall", optional_number(g.recall())},
                       {"flagged_list", g.flagged}};
  }
  return j.dump(2);
}

}  // namespace kcgmm
