// The self-contained HTML report (report.hpp).
//
// The page is written in this order: the static summary tables (readable
// without JavaScript), the data as one JSON block, the voxels as one base64
// line per frame in a text block (decoded lazily by the page), then the
// front-end bundle and its style sheet, inlined.
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/report/overlay.hpp>
#include <kcgmm/report/report.hpp>

#include "report/assets.hpp"
#include "report/encoding.hpp"
#include "report/report_data.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace kcgmm {
namespace {

using json = nlohmann::ordered_json;
constexpr float kMissing = std::numeric_limits<float>::quiet_NaN();

std::string base_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

using report::html_escape;

// JSON inside <script>: "</script" would end the element and "<!--" change
// how it is parsed; every "<" is in a JSON string, where \u003c means the same.
std::string script_safe(const std::string& json_text) {
  std::string out;
  out.reserve(json_text.size());
  for (const char c : json_text) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

std::string fixed(double value, int decimals = 2) {
  if (!std::isfinite(value)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// ---------------------------------------------------------------------------
// The paper's own numbers (section 4, table 1), for the models it used.

struct PaperHand {
  double center_cm = 0.33, angle_deg = 8.51, joint_cm = 0.5;
};
struct PaperBodyRow {
  const char* name;
  double rel_mean, rel_rms, rel_p95, abs_mean, abs_rms, abs_p95;  // cm
};
constexpr PaperBodyRow kPaperBody[] = {
    {"Paper, S2 Combo_1 WRB 1–1202", 15.3, 16.8, 31.5, 13.7, 15.2, 28.7},
    {"Paper, S4 Combo_4 WRB 1–1220", 17.7, 23.6, 34.5, 17.7, 19.6, 33.3},
};

bool is_paper_hand(const Model& model) { return model.name == "hand"; }
bool is_paper_body(const Model& model) { return model.name.rfind("body", 0) == 0; }

std::string stat_cells(const Statistics& s, double scale) {
  std::string row;
  for (const double v : {s.mean, s.rms, s.median, s.mode, s.p95, s.max}) row += "<td>" + fixed(v * scale) + "</td>";
  row += "<td>" + std::to_string(s.count) + "</td>";
  return row;
}

std::string summary_tables(const Model& model, const std::optional<EvalReport>& evaluation,
                           const std::vector<PoseRecord>& estimate) {
  std::ostringstream html;
  if (evaluation) {
    const EvalReport& r = *evaluation;
    const bool hand = is_paper_hand(model);
    html << "<table class=\"stats\" id=\"summary-five\"><caption>Error against ground truth "
            "(the paper's statistics, fig. 4–6)</caption>\n<thead><tr><th>Error</th><th>Mean abs.</th><th>RMS</th>"
            "<th>Median</th><th>Mode</th><th>95th</th><th>Max</th><th>Samples</th>"
         << (hand ? "<th>Paper, mean abs.</th>" : "") << "</tr></thead><tbody>\n";
    html << "<tr><th>Joint position (cm)</th>" << stat_cells(r.joint_error, 100)
         << (hand ? "<td>" + fixed(PaperHand{}.joint_cm) + "</td>" : "") << "</tr>\n";
    if (r.relative_joint_error)
      html << "<tr><th>Joint position rel. to " << html_escape(r.relative_to) << " (cm)</th>"
           << stat_cells(*r.relative_joint_error, 100) << (hand ? "<td></td>" : "") << "</tr>\n";
    if (r.center_error)
      html << "<tr><th>Segment centre (cm)</th>" << stat_cells(*r.center_error, 100)
           << (hand ? "<td>" + fixed(PaperHand{}.center_cm) + "</td>" : "") << "</tr>\n";
    if (r.angle_error_deg)
      html << "<tr><th>Segment angle (°)</th>" << stat_cells(*r.angle_error_deg, 1)
           << (hand ? "<td>" + fixed(PaperHand{}.angle_deg) + "</td>" : "") << "</tr>\n";
    html << "</tbody></table>\n";
    if (!r.center_error)
      html << "<p class=\"note\" id=\"no-segment-error\">The truth has no segments (joint positions only, e.g. "
              "HumanEva's 15 joints), so there is no segment centre or angle error.</p>\n";
    if (hand) html << "<p class=\"note\">Paper: synthetic hand, 430 frames, 0.5 cm voxels (section 4).</p>\n";

    if (r.relative_joint_error) {
      html << "<table class=\"stats\" id=\"summary-humaneva\"><caption>Joint position error, HumanEva style "
              "(table 1; cm; relative to "
           << html_escape(r.relative_to)
           << ")</caption>\n<thead><tr><th rowspan=\"2\"></th><th colspan=\"3\">Rel. 3-D error</th>"
              "<th colspan=\"3\">Abs. 3-D error</th></tr>\n<tr><th>Mean</th><th>RMS</th><th>95th</th><th>Mean</th>"
              "<th>RMS</th><th>95th</th></tr></thead><tbody>\n";
      const Statistics& rel = *r.relative_joint_error;
      const Statistics& abs = r.joint_error;
      html << "<tr class=\"this-run\"><th>This run (" << r.frames.evaluated.size() << " frames)</th>";
      for (const double v : {rel.mean, rel.rms, rel.p95, abs.mean, abs.rms, abs.p95})
        html << "<td>" << fixed(v * 100) << "</td>";
      html << "</tr>\n";
      if (is_paper_body(model))
        for (const PaperBodyRow& p : kPaperBody) {
          html << "<tr class=\"paper\"><th>" << p.name << "</th>";
          for (const double v : {p.rel_mean, p.rel_rms, p.rel_p95, p.abs_mean, p.abs_rms, p.abs_p95})
            html << "<td>" << fixed(v, 1) << "</td>";
          html << "</tr>\n";
        }
      html << "</tbody></table>\n";
    }
  }

  // Frames and tracking diagnostics, with or without truth.
  std::size_t warnings = 0, empty = 0, not_converged = 0, with_iterations = 0, with_seconds = 0;
  double iterations = 0, seconds = 0;
  for (const PoseRecord& e : estimate) {
    warnings += !e.warnings.empty();
    empty += e.empty;
    not_converged += e.converged && !*e.converged;
    if (e.iterations) iterations += *e.iterations, ++with_iterations;
    if (e.seconds) seconds += *e.seconds, ++with_seconds;
  }
  html << "<table class=\"frames\" id=\"summary-frames\"><caption>Frames</caption><tbody>\n";
  auto row = [&](const std::string& name, const std::string& value) {
    html << "<tr><th>" << name << "</th><td>" << value << "</td></tr>\n";
  };
  row("Estimated frames", std::to_string(estimate.size()) + " (" + std::to_string(estimate.front().frame) + "–" +
                              std::to_string(estimate.back().frame) + ")");
  if (evaluation) {
    const FrameMatch& m = evaluation->frames;
    row("Evaluated against truth", std::to_string(m.evaluated.size()));
    row("Lost (mean joint error &gt; " + fixed(evaluation->lost_threshold * 100, 1) + " cm)",
        std::to_string(evaluation->lost_frames.size()));
    if (m.skipped) row("Skipped at the start", std::to_string(m.skipped));
    if (!m.truth_only.empty()) row("Truth only (no estimate)", std::to_string(m.truth_only.size()));
    if (!m.estimate_only.empty()) row("Estimate only (no truth)", std::to_string(m.estimate_only.size()));
    if (!m.no_common_joints.empty()) row("No joint in common", std::to_string(m.no_common_joints.size()));
    if (!evaluation->truth_only_joints.empty() || !evaluation->estimate_only_joints.empty()) {
      std::string names;
      for (const auto& n : evaluation->truth_only_joints) names += (names.empty() ? "" : ", ") + html_escape(n);
      for (const auto& n : evaluation->estimate_only_joints) names += (names.empty() ? "" : ", ") + html_escape(n);
      row("Joints on one side only (not compared)", names);
    }
  }
  row("Frames with warnings", std::to_string(warnings));
  row("Empty frames (no voxels)", std::to_string(empty));
  if (not_converged) row("Not converged", std::to_string(not_converged));
  if (with_iterations) row("Mean EM iterations", fixed(iterations / double(with_iterations), 1));
  if (with_seconds) row("Mean time per frame", fixed(1000 * seconds / double(with_seconds), 1) + " ms");
  html << "</tbody></table>\n";
  return html.str();
}

json stats_json(const Statistics& s) {
  return {{"mean", s.mean}, {"rms", s.rms}, {"median", s.median}, {"mode", s.mode},
          {"p95", s.p95},   {"max", s.max}, {"count", s.count}};
}

json histogram_json(const std::vector<double>& sample, double scale, const std::string& unit) {
  if (sample.empty()) return nullptr;
  const report::Histogram h = report::mode_histogram(sample);
  return {{"min", h.min * scale}, {"width", h.width * scale}, {"counts", h.counts}, {"unit", unit}};
}

// Per frame: cx cy cz qx qy qz qw of each model segment (NaN where missing).
std::vector<float> segment_array(const Model& model, const std::vector<const PoseRecord*>& records,
                                 const std::string& file, bool required) {
  const std::size_t K = model.segments.size();
  std::vector<float> out(records.size() * K * 7, kMissing);
  for (std::size_t f = 0; f < records.size(); ++f) {
    if (!records[f]) continue;
    for (std::size_t s = 0; s < K; ++s) {
      const auto it = records[f]->segments.find(model.segments[s].name);
      if (it == records[f]->segments.end()) {
        if (required)
          throw InputError(file, "frame " + std::to_string(records[f]->frame) + " has no segment \"" +
                                     model.segments[s].name + "\" of model \"" + model.name + "\"");
        continue;
      }
      const Eigen::Quaterniond q(so3::project(it->second.rotation));
      const double values[7] = {
          it->second.center.x(), it->second.center.y(), it->second.center.z(), q.x(), q.y(), q.z(), q.w()};
      for (int v = 0; v < 7; ++v) out[(f * K + s) * 7 + v] = static_cast<float>(values[v]);
    }
  }
  return out;
}

std::vector<float> point_array(const std::vector<std::string>& names, const std::vector<const PoseRecord*>& records) {
  std::vector<float> out(records.size() * names.size() * 3, kMissing);
  for (std::size_t f = 0; f < records.size(); ++f) {
    if (!records[f]) continue;
    for (std::size_t p = 0; p < names.size(); ++p) {
      const auto it = records[f]->joints.find(names[p]);
      if (it == records[f]->joints.end()) continue;
      for (int a = 0; a < 3; ++a) out[(f * names.size() + p) * 3 + a] = static_cast<float>(it->second[a]);
    }
  }
  return out;
}

bool every_record_has(const std::vector<PoseRecord>& records, const std::string& joint) {
  return std::all_of(records.begin(), records.end(), [&](const PoseRecord& r) { return r.joints.count(joint) > 0; });
}

std::string resolve_reference(const Model& model, const ReportOptions& options, const ReportInputs& inputs) {
  if (options.relative_to != "auto") return options.relative_to;
  const std::vector<std::string> names = report::point_names(model);
  if (std::find(names.begin(), names.end(), "pelvis") == names.end()) return "";
  if (!inputs.truth || !every_record_has(*inputs.truth, "pelvis") || !every_record_has(inputs.estimate, "pelvis"))
    return "";
  return "pelvis";
}

struct EncodedVoxels {
  std::vector<std::string> lines;  // one per frame index, empty when none
  json frames = json::array();
  std::size_t frames_with_voxels = 0, records_without_frame = 0, read = 0, shown = 0, bytes = 0;
};

EncodedVoxels encode_frames(const std::vector<PoseRecord>& estimate, const FrameSource& source, std::size_t max_voxels,
                            const ProgressCallback& progress) {
  EncodedVoxels out;
  const std::size_t n = estimate.size();
  const std::vector<long> files = match_frame_files(estimate, source);
  std::vector<report::VoxelFrame> reduced(n);
  std::vector<std::size_t> shown(n, 0);
  out.lines.assign(n, "");
  std::vector<std::exception_ptr> errors(n);
  // Frames are independent: read and encode them in parallel, in blocks so
  // that progress is reported and memory stays bounded by the encoded text.
  constexpr std::size_t kBlock = 64;
  for (std::size_t begin = 0; begin < n; begin += kBlock) {
    const std::size_t end = std::min(n, begin + kBlock);
#pragma omp parallel for schedule(dynamic)
    for (long f = long(begin); f < long(end); ++f) {
      if (files[f] < 0) continue;
      try {
        const PointSet points = source.load(std::size_t(files[f]));
        report::VoxelFrame frame = report::reduce_voxels(points, max_voxels);
        if (!frame.indices.empty()) out.lines[f] = report::encode_voxel_indices(frame.indices);
        shown[f] = frame.indices.size();
        frame.indices = {};  // only the counts are kept
        reduced[f] = std::move(frame);
      } catch (...) {
        errors[f] = std::current_exception();
      }
    }
    for (std::size_t f = begin; f < end; ++f)
      if (errors[f]) std::rethrow_exception(errors[f]);
    if (progress) progress(end, n);
  }
  for (std::size_t f = 0; f < n; ++f) {
    if (files[f] < 0) {
      ++out.records_without_frame;
      out.frames.push_back(nullptr);
      continue;
    }
    const report::VoxelFrame& v = reduced[f];
    out.read += v.input_points;
    if (out.lines[f].empty()) {
      out.frames.push_back({{"n", 0}, {"total", v.input_points}, {"source", source.name(std::size_t(files[f]))}});
      continue;
    }
    ++out.frames_with_voxels;
    out.shown += shown[f];
    out.bytes += out.lines[f].size();
    out.frames.push_back({{"origin", {v.origin.x(), v.origin.y(), v.origin.z()}},
                          {"cell", v.cell},
                          {"dims", {v.dims[0], v.dims[1], v.dims[2]}},
                          {"n", shown[f]},
                          {"total", v.input_points},
                          {"coarsening", v.coarsening},
                          {"source", source.name(std::size_t(files[f]))}});
  }
  return out;
}

// The camera views as page data, and their summary table (per camera: mean
// and least IoU over the frames that have one, the frame of the least).
struct EncodedCameras {
  json data;
  std::string table;
  std::size_t bytes = 0;
};

EncodedCameras encode_cameras(const CameraViews& views, const std::vector<PoseRecord>& estimate,
                              const std::string& poses_name) {
  std::map<long, std::size_t> index_of;
  for (std::size_t f = 0; f < estimate.size(); ++f) index_of[estimate[f].frame] = f;
  const std::size_t n = estimate.size(), C = views.cameras.size();
  std::vector<std::size_t> record_of(views.frames.size());
  for (std::size_t k = 0; k < views.frames.size(); ++k) {
    const auto it = index_of.find(views.frames[k]);
    if (it == index_of.end())
      throw InputError(poses_name,
                       "the camera views have frame " + std::to_string(views.frames[k]) + ", which no record has");
    record_of[k] = it->second;
  }
  EncodedCameras out;
  json iou = json::array(), pictures = json::array();
  std::ostringstream table;
  table << "<table class=\"stats\" id=\"summary-cameras\"><caption>Camera views: IoU of the projected model with "
           "the silhouette</caption>\n<thead><tr><th>Camera</th><th>Mean</th><th>Min</th><th>Frame of min</th>"
           "<th>Frames</th></tr></thead><tbody>\n";
  bool any_iou = false;
  for (std::size_t c = 0; c < C; ++c) {
    json row = json::array();
    for (std::size_t f = 0; f < n; ++f) row.push_back(nullptr);
    double sum = 0, least = std::numeric_limits<double>::infinity();
    long least_frame = -1;
    std::size_t counted = 0;
    for (std::size_t k = 0; k < views.frames.size(); ++k) {
      const double v = views.iou[c][k];
      if (!std::isfinite(v)) continue;
      row[record_of[k]] = v;
      sum += v;
      ++counted;
      if (v < least) least = v, least_frame = views.frames[k];
    }
    any_iou = any_iou || counted > 0;
    iou.push_back(row);
    table << "<tr><th>" << html_escape(views.cameras[c]) << "</th><td>"
          << fixed(counted ? sum / double(counted) : std::numeric_limits<double>::quiet_NaN(), 3) << "</td><td>"
          << fixed(counted ? least : std::numeric_limits<double>::quiet_NaN(), 3) << "</td><td>"
          << (least_frame >= 0 ? std::to_string(least_frame) : "–") << "</td><td>" << counted << "</td></tr>\n";
    json jpegs = json::array();
    for (const auto& bytes : views.pictures[c]) {
      jpegs.push_back(report::base64(bytes));
      out.bytes += jpegs.back().get_ref<const std::string&>().size();
    }
    pictures.push_back(jpegs);
  }
  table << "</tbody></table>\n";
  if (any_iou) out.table = table.str();
  json records = json::array();
  for (const std::size_t k : views.picture_records) records.push_back(record_of[k]);
  out.data = {{"names", views.cameras},
              {"iou", any_iou ? iou : json(nullptr)},
              {"pictures",
               {{"records", records},
                {"width", views.width},
                {"height", views.height},
                {"format", "image/jpeg"},
                {"data", pictures}}}};
  return out;
}

void write_text_atomically(const std::string& path, const std::vector<std::string_view>& parts) {
  io::write_atomically(path, [&](std::ostream& out) {
    for (const std::string_view part : parts) out.write(part.data(), std::streamsize(part.size()));
  });
}

}  // namespace

std::string ReportOptions::validate() const {
  if (!(std::isfinite(lost_threshold) && lost_threshold > 0))
    return "ReportOptions.lost_threshold must be a positive number of metres";
  if (skip < 0) return "ReportOptions.skip must be ≥ 0";
  static const std::set<std::string> axes = {"x", "y", "z", "-x", "-y", "-z", "+x", "+y", "+z"};
  if (!axes.count(up)) return "ReportOptions.up must be one of x, y, z, -x, -y, -z (got \"" + up + "\")";
  if (ellipsoid_sigma != 1 && ellipsoid_sigma != 2) return "ReportOptions.ellipsoid_sigma must be 1 or 2";
  return "";
}

bool report_frontend_available() { return !report::report_script().empty(); }

Model model_for_poses(const std::vector<PoseRecord>& records, const std::string& override_name,
                      const std::string& file) {
  if (!override_name.empty()) return resolve_model(override_name);
  std::string name;
  for (const PoseRecord& r : records) {
    if (r.model.empty()) continue;
    if (name.empty()) name = r.model;
    else if (r.model != name)
      throw InputError(file, "frame " + std::to_string(r.frame) + " is of model \"" + r.model +
                                 "\", earlier frames of \"" + name + "\" (use --model to choose)");
  }
  if (name.empty()) throw InputError(file, "no record names its model (use --model)");
  return resolve_model(name);
}

std::vector<long> match_frame_files(const std::vector<PoseRecord>& records, const FrameSource& frames) {
  std::map<std::string, long> by_name;
  for (std::size_t i = 0; i < frames.size(); ++i) by_name.emplace(base_name(frames.name(i)), long(i));
  std::vector<long> out;
  out.reserve(records.size());
  for (const PoseRecord& r : records) {
    long index = -1;
    if (!r.source.empty()) {
      const auto it = by_name.find(base_name(r.source));
      if (it != by_name.end()) index = it->second;
    }
    if (index < 0 && r.frame >= 0 && std::size_t(r.frame) < frames.size()) index = r.frame;
    out.push_back(index);
  }
  return out;
}

ReportSummary write_report(const ReportInputs& inputs, const ReportOptions& options, const std::string& out_path,
                           const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);
  if (!inputs.model) throw OptionError("ReportInputs.model is not set");
  if (!report_frontend_available())
    throw Error("this kcgmm was built without the report front-end (KCGMM_BUILD_REPORT=OFF or no npm at build time)");
  const Model& model = *inputs.model;
  const std::string poses_name = inputs.poses_name.empty() ? "poses" : inputs.poses_name;
  if (inputs.estimate.empty()) throw InputError(poses_name, "no pose records");

  std::vector<PoseRecord> estimate = inputs.estimate;
  std::stable_sort(estimate.begin(), estimate.end(),
                   [](const PoseRecord& a, const PoseRecord& b) { return a.frame < b.frame; });
  for (std::size_t f = 1; f < estimate.size(); ++f)
    if (estimate[f].frame == estimate[f - 1].frame)
      throw InputError(poses_name, "frame " + std::to_string(estimate[f].frame) + " appears more than once");
  const std::size_t frames = estimate.size();
  std::vector<const PoseRecord*> estimate_records(frames), truth_for(frames, nullptr);
  for (std::size_t f = 0; f < frames; ++f) estimate_records[f] = &estimate[f];

  ReportSummary summary;
  summary.frames = frames;
  const std::vector<std::string> points = report::point_names(model);
  json data = json::object();
  data["schema"] = "kcgmm.report/1";
  const std::string title = options.title.empty() ? "kcgmm report: " + base_name(poses_name) : options.title;
  data["title"] = title;
  data["inputs"] = {{"poses", inputs.poses_name},
                    {"truth", inputs.truth ? inputs.truth_name : ""},
                    {"frames", inputs.frames ? inputs.frames_name : ""},
                    {"model", model.name}};
  data["view"] = {{"up", options.up}, {"sigma", options.ellipsoid_sigma}};

  json segments = json::array();
  for (const Segment& s : model.segments)
    segments.push_back(
        {{"name", s.name}, {"sigma", {std::sqrt(s.lambda.x()), std::sqrt(s.lambda.y()), std::sqrt(s.lambda.z())}}});
  json edges = json::array();
  for (const auto& [a, b] : report::skeleton_edges(model)) edges.push_back({a, b});
  data["model"] = {{"name", model.name}, {"segments", segments}, {"points", points}, {"edges", edges}};

  // Per-frame records and diagnostics.
  json numbers = json::array(), iterations = json::array(), objective = json::array(), seconds = json::array(),
       num_points = json::array(), converged = json::array(), empty = json::array(), warnings = json::array(),
       sources = json::array();
  for (const PoseRecord& e : estimate) {
    numbers.push_back(e.frame);
    iterations.push_back(e.iterations ? json(*e.iterations) : json(nullptr));
    objective.push_back(e.objective ? json(*e.objective) : json(nullptr));
    seconds.push_back(e.seconds ? json(*e.seconds) : json(nullptr));
    num_points.push_back(e.points ? json(*e.points) : json(nullptr));
    converged.push_back(e.converged ? json(*e.converged) : json(nullptr));
    empty.push_back(e.empty);
    warnings.push_back(e.warnings);
    sources.push_back(e.source);
  }
  data["frames"] = {{"count", frames},        {"number", numbers},  {"iterations", iterations},
                    {"objective", objective}, {"seconds", seconds}, {"points", num_points},
                    {"converged", converged}, {"empty", empty},     {"warnings", warnings},
                    {"source", sources}};
  data["estimate"] = {{"segments", report::float32_base64(segment_array(model, estimate_records, poses_name, true))},
                      {"points", report::float32_base64(point_array(points, estimate_records))}};

  std::optional<EvalReport> evaluation;
  if (inputs.truth) {
    const std::string truth_name = inputs.truth_name.empty() ? "truth" : inputs.truth_name;
    EvalOptions eval_options;
    eval_options.relative_to = resolve_reference(model, options, inputs);
    eval_options.lost_threshold = options.lost_threshold;
    eval_options.skip = options.skip;
    eval_options.truth_name = truth_name;
    eval_options.estimate_name = poses_name;
    evaluation = evaluate(*inputs.truth, estimate, eval_options);
    summary.relative_to = eval_options.relative_to;

    std::map<long, const PoseRecord*> truth_by_frame;
    for (const PoseRecord& t : *inputs.truth) truth_by_frame[t.frame] = &t;  // duplicates rejected by evaluate()
    bool truth_has_segments = false;
    for (std::size_t f = 0; f < frames; ++f) {
      const auto it = truth_by_frame.find(estimate[f].frame);
      if (it != truth_by_frame.end()) {
        truth_for[f] = it->second;
        truth_has_segments = truth_has_segments || !it->second->segments.empty();
      }
    }
    const report::FrameErrors errors = report::frame_errors(model, estimate, truth_for, *evaluation);
    // evaluate()'s own per-frame mean joint error where it has one.
    std::vector<float> joint_mean = errors.joint_mean;
    std::map<long, std::size_t> index_of;
    for (std::size_t f = 0; f < frames; ++f) index_of[estimate[f].frame] = f;
    for (std::size_t k = 0; k < evaluation->frames.evaluated.size(); ++k)
      joint_mean[index_of.at(evaluation->frames.evaluated[k])] =
          static_cast<float>(evaluation->per_frame_joint_error[k]);
    const std::set<long> lost(evaluation->lost_frames.begin(), evaluation->lost_frames.end());
    json lost_index = json::array();
    for (std::size_t f = 0; f < frames; ++f)
      if (lost.count(estimate[f].frame)) lost_index.push_back(f);

    json truth_json = {
        {"name", truth_name},
        {"segments", truth_has_segments
                         ? json(report::float32_base64(segment_array(model, truth_for, truth_name, false)))
                         : json(nullptr)},
        {"points", report::float32_base64(point_array(points, truth_for))}};
    data["truth"] = truth_json;
    json per_joint = json::object(), per_segment = json::object();
    for (const auto& [name, s] : evaluation->per_joint) per_joint[name] = stats_json(s);
    for (const auto& [name, s] : evaluation->per_segment)
      per_segment[name] = {{"center", stats_json(s.center_error)}, {"angle", stats_json(s.angle_error_deg)}};
    data["evaluation"] = {
        {"relative_to", evaluation->relative_to},
        {"lost_threshold", evaluation->lost_threshold},
        {"lost", lost_index},
        {"joint", stats_json(evaluation->joint_error)},
        {"relative", evaluation->relative_joint_error ? stats_json(*evaluation->relative_joint_error) : json(nullptr)},
        {"center", evaluation->center_error ? stats_json(*evaluation->center_error) : json(nullptr)},
        {"angle", evaluation->angle_error_deg ? stats_json(*evaluation->angle_error_deg) : json(nullptr)},
        {"per_joint", per_joint},
        {"per_segment", per_segment},
        {"per_frame",
         {{"joint", report::float32_base64(joint_mean)},
          {"relative", report::float32_base64(errors.relative_mean)},
          {"center", report::float32_base64(errors.center_mean)},
          {"angle", report::float32_base64(errors.angle_mean)},
          {"joint_by_point", report::float32_base64(errors.joint)}}},
        {"histograms",
         {{"joint", histogram_json(errors.joint_sample, 100, "cm")},
          {"relative", histogram_json(errors.relative_sample, 100, "cm")},
          {"center", histogram_json(errors.center_sample, 100, "cm")},
          {"angle", histogram_json(errors.angle_sample, 1, "°")}}},
    };
    if (is_paper_hand(model))
      data["paper"] = {{"model", "hand"}, {"joint_mean_cm", 0.5}, {"center_mean_cm", 0.33}, {"angle_mean_deg", 8.51}};
    else if (is_paper_body(model))
      data["paper"] = {{"model", "body"},
                       {"s2_abs_mean_cm", 13.7},
                       {"s4_abs_mean_cm", 17.7},
                       {"s2_rel_mean_cm", 15.3},
                       {"s4_rel_mean_cm", 17.7}};
  }

  std::string camera_table;
  if (inputs.camera_views) {
    EncodedCameras cameras = encode_cameras(*inputs.camera_views, estimate, poses_name);
    data["cameras"] = std::move(cameras.data);
    camera_table = std::move(cameras.table);
    summary.camera_bytes = cameras.bytes;
  }

  EncodedVoxels voxels;
  voxels.lines.assign(frames, "");
  if (inputs.frames) {
    voxels = encode_frames(estimate, *inputs.frames, options.max_voxels_per_frame, progress);
    summary.frames_with_voxels = voxels.frames_with_voxels;
    summary.records_without_frame = voxels.records_without_frame;
    summary.voxels_read = voxels.read;
  }
  data["voxels"] = {{"encoding", "zlib(delta-varint(sorted (i*ny+j)*nz+k)), base64; one line per frame"},
                    {"cap", options.max_voxels_per_frame},
                    {"frames", inputs.frames ? voxels.frames : json(nullptr)}};

  std::string voxel_text;
  voxel_text.reserve(voxels.bytes + frames);
  for (std::size_t f = 0; f < frames; ++f) {
    voxel_text += voxels.lines[f];
    voxel_text += '\n';
  }
  summary.voxel_bytes = voxels.bytes;
  summary.voxels_shown = voxels.shown;

  const std::string head =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta name=\"generator\" content=\"kcgmm report\">\n<title>" +
      html_escape(title) + "</title>\n<style>\n";
  std::ostringstream body;
  body << "</style>\n</head>\n<body>\n<header><h1>" << html_escape(title) << "</h1>\n<p class=\"inputs\">Model <b>"
       << html_escape(model.name) << "</b> · poses <code>" << html_escape(inputs.poses_name) << "</code>";
  if (inputs.truth) body << " · truth <code>" << html_escape(inputs.truth_name) << "</code>";
  if (inputs.frames) body << " · frames <code>" << html_escape(inputs.frames_name) << "</code>";
  body << "</p></header>\n<section id=\"summary\"><h2>Summary</h2>\n"
       << summary_tables(model, evaluation, estimate) << camera_table
       << "</section>\n<main id=\"app\"><noscript>The viewer and the plots need JavaScript.</noscript></main>\n"
          "<script type=\"application/json\" id=\"kcgmm-data\">"
       << script_safe(data.dump()) << "</script>\n<script type=\"text/plain\" id=\"kcgmm-voxels\">\n";
  const std::string before_voxels = body.str();
  const std::string after_voxels = "</script>\n<script>\n";
  const std::string tail = "\n</script>\n</body>\n</html>\n";
  const std::string_view script = report::report_script(), style = report::report_style();
  write_text_atomically(out_path, {head, style, before_voxels, voxel_text, after_voxels, script, tail});
  summary.bytes = head.size() + style.size() + before_voxels.size() + voxel_text.size() + after_voxels.size() +
                  script.size() + tail.size();
  summary.evaluation = std::move(evaluation);
  return summary;
}

}  // namespace kcgmm
