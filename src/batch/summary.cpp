// Merging a batch (batch.hpp): summary.csv and a self-contained summary.html
// from every sequence's marker, eval.json and poses.jsonl.
#include "batch/status.hpp"
#include "io/file_util.hpp"
#include "report/encoding.hpp"

#include <kcgmm/batch/batch.hpp>
#include <kcgmm/core/poses.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace kcgmm {

namespace {

namespace fs = std::filesystem;
using report::html_escape;

std::optional<double> number_at(const nlohmann::json& j, const char* object, const char* field) {
  if (!j.contains(object) || !j[object].is_object() || !j[object].contains(field)) return std::nullopt;
  const auto& v = j[object][field];
  return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
}

// Adds eval.json's statistics and per-frame errors to the row; false when the
// file is missing or unreadable.
bool read_evaluation(const fs::path& path, SummaryRow& row) {
  std::ifstream in(path);
  if (!in) return false;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    row.joint_mean = number_at(j, "joint_error", "mean");
    row.joint_rms = number_at(j, "joint_error", "rms");
    row.joint_p95 = number_at(j, "joint_error", "p95");
    row.relative_mean = number_at(j, "relative_joint_error", "mean");
    row.relative_rms = number_at(j, "relative_joint_error", "rms");
    row.relative_p95 = number_at(j, "relative_joint_error", "p95");
    if (j.contains("lost_frames") && j["lost_frames"].is_number())
      row.lost_frames = j["lost_frames"].get<std::size_t>();
    if (j.contains("per_frame_joint_error") && j.contains("frames") && j["frames"].contains("evaluated_list")) {
      row.plot_values = j["per_frame_joint_error"].get<std::vector<double>>();
      row.plot_frames = j["frames"]["evaluated_list"].get<std::vector<long>>();
      if (row.plot_frames.size() != row.plot_values.size()) row.plot_frames.clear(), row.plot_values.clear();
      row.plot_is_error = true;
    }
    return true;
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

SummaryRow summarise(const BatchSequence& s, const fs::path& dir) {
  SummaryRow row;
  row.name = s.name;
  const fs::path poses = dir / "poses.jsonl";
  const auto marker = batch::read_status((dir / batch::kStatusFile).string());
  if (!marker) {
    row.status = fs::exists(poses) ? "incomplete" : "missing";
    if (fs::exists(poses)) {
      std::ifstream in(poses);
      row.frames = static_cast<std::size_t>(std::count(std::istreambuf_iterator<char>(in), {}, '\n'));
    }
    return row;
  }
  row.status = marker->fingerprint != s.fingerprint ? "stale" : marker->status;
  row.error = marker->status == "failed" ? marker->error
              : row.status == "stale"    ? "run for another manifest row: run kcgmm batch again"
                                         : "";
  row.frames = marker->frames;
  row.seconds = marker->seconds;
  if (marker->track_seconds > 0) row.fps = (marker->frames - marker->resumed_frames) / marker->track_seconds;
  if (marker->status != "done") return row;
  if (!read_evaluation(dir / "eval.json", row) && fs::exists(poses)) {
    for (const PoseRecord& r : read_poses(poses.string()))
      if (r.iterations) {
        row.plot_frames.push_back(r.frame);
        row.plot_values.push_back(*r.iterations);
      }
  }
  return row;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string format(std::optional<double> v, double scale, const char* spec) {
  if (!v) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, *v * scale);
  return buf;
}

void write_csv(std::ostream& out, const std::vector<SummaryRow>& rows) {
  out << "name,status,frames,joint_mean_m,joint_rms_m,joint_p95_m,relative_mean_m,relative_rms_m,relative_p95_m,"
         "lost_frames,fps,seconds,error\n";
  for (const SummaryRow& r : rows) {
    out << csv_field(r.name) << "," << r.status << "," << r.frames;
    for (const auto& v : {r.joint_mean, r.joint_rms, r.joint_p95, r.relative_mean, r.relative_rms, r.relative_p95})
      out << "," << format(v, 1, "%.6g");
    out << "," << (r.lost_frames ? std::to_string(*r.lost_frames) : "") << "," << format(r.fps, 1, "%.1f") << ","
        << format(r.seconds, 1, "%.2f") << "," << csv_field(r.error) << "\n";
  }
}

// A line plot of the row's series as inline SVG (frame on x).
std::string svg_plot(const SummaryRow& r) {
  if (r.plot_values.empty()) return "<p class=\"none\">nothing to plot</p>";
  const double scale = r.plot_is_error ? 100.0 : 1.0;  // cm
  const double w = 640, h = 150, left = 48, right = 8, top = 8, bottom = 22;
  const long f0 = *std::min_element(r.plot_frames.begin(), r.plot_frames.end());
  const long f1 = std::max(f0 + 1, *std::max_element(r.plot_frames.begin(), r.plot_frames.end()));
  double vmax = 0;
  for (double v : r.plot_values)
    if (std::isfinite(v)) vmax = std::max(vmax, v * scale);
  if (r.plot_is_error) vmax = std::max(vmax, 16.0);  // the 15 cm lost line stays in view
  if (vmax <= 0) vmax = 1;
  auto x = [&](long f) { return left + (w - left - right) * double(f - f0) / double(f1 - f0); };
  auto y = [&](double v) { return top + (h - top - bottom) * (1 - v / vmax); };
  std::ostringstream svg;
  svg.precision(4);
  svg << "<svg viewBox=\"0 0 " << w << " " << h << "\" width=\"" << w << "\" height=\"" << h << "\">"
      << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << w - left - right << "\" height=\""
      << h - top - bottom << "\" class=\"frame\"/>";
  if (r.plot_is_error)
    svg << "<line x1=\"" << left << "\" x2=\"" << w - right << "\" y1=\"" << y(15) << "\" y2=\"" << y(15)
        << "\" class=\"lost\"/><text x=\"" << w - right - 4 << "\" y=\"" << y(15) - 3
        << "\" text-anchor=\"end\" class=\"small\">lost (15 cm)</text>";
  svg << "<polyline class=\"series\" points=\"";
  for (std::size_t k = 0; k < r.plot_values.size(); ++k)
    if (std::isfinite(r.plot_values[k])) svg << x(r.plot_frames[k]) << "," << y(r.plot_values[k] * scale) << " ";
  svg << "\"/>";
  svg << "<text x=\"" << left - 4 << "\" y=\"" << top + 10 << "\" text-anchor=\"end\" class=\"small\">" << vmax
      << "</text><text x=\"" << left - 4 << "\" y=\"" << h - bottom << "\" text-anchor=\"end\" class=\"small\">0</text>"
      << "<text x=\"" << left << "\" y=\"" << h - 6 << "\" class=\"small\">frame " << f0 << "</text><text x=\""
      << w - right << "\" y=\"" << h - 6 << "\" text-anchor=\"end\" class=\"small\">" << f1 << "</text></svg>";
  svg << "<p class=\"caption\">" << (r.plot_is_error ? "mean joint error per frame (cm)" : "EM iterations per frame")
      << "</p>";
  return svg.str();
}

void write_html(std::ostream& out, const Manifest& manifest, const MergeReport& m) {
  out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>kcgmm batch: "
      << html_escape(manifest.path) << "</title><style>"
      << "body{font:14px/1.4 system-ui,sans-serif;margin:2em;color:#222}table{border-collapse:collapse}"
         "th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}td.l,th.l{text-align:left}"
         "tr.failed td,tr.stale td,tr.incomplete td,tr.missing td{background:#fde8e8}"
         "svg .frame{fill:#fafafa;stroke:#bbb}svg .series{fill:none;stroke:#1f6fb4;stroke-width:1.5}"
         "svg .lost{stroke:#c33;stroke-dasharray:4 3}svg .small{font-size:10px;fill:#555}"
         ".caption,.none{color:#555;margin:0 0 1.5em}h2{font-size:1.1em;margin:1.5em 0 .3em}"
      << "</style></head><body>\n<h1>kcgmm batch</h1>\n<p>Manifest " << html_escape(manifest.path) << ": "
      << m.rows.size() << " sequences, " << m.done << " done, " << m.failed << " failed, " << m.incomplete
      << " incomplete, " << m.missing
      << " missing. Joint errors in cm (relative: with the reference joint, usually "
         "the pelvis, subtracted), lost = frames with a mean joint error over 15 cm.</p>\n";
  out << "<table><tr><th class=\"l\">sequence</th><th class=\"l\">status</th><th>frames</th><th>mean</th><th>RMS</th>"
         "<th>95th</th><th>rel. mean</th><th>rel. RMS</th><th>rel. 95th</th><th>lost</th><th>frames/s</th>"
         "<th>seconds</th><th class=\"l\">error</th></tr>\n";
  for (const SummaryRow& r : m.rows) {
    out << "<tr class=\"" << html_escape(r.status) << "\"><td class=\"l\"><a href=\"#" << html_escape(r.name) << "\">"
        << html_escape(r.name) << "</a></td><td class=\"l\">" << html_escape(r.status) << "</td><td>" << r.frames
        << "</td>";
    for (const auto& v : {r.joint_mean, r.joint_rms, r.joint_p95, r.relative_mean, r.relative_rms, r.relative_p95})
      out << "<td>" << format(v, 100, "%.2f") << "</td>";
    out << "<td>" << (r.lost_frames ? std::to_string(*r.lost_frames) : "") << "</td><td>" << format(r.fps, 1, "%.1f")
        << "</td><td>" << format(r.seconds, 1, "%.2f") << "</td><td class=\"l\">" << html_escape(r.error)
        << "</td></tr>\n";
  }
  out << "</table>\n";
  for (const SummaryRow& r : m.rows)
    out << "<h2 id=\"" << html_escape(r.name) << "\">" << html_escape(r.name) << " (" << html_escape(r.status)
        << ")</h2>\n"
        << svg_plot(r) << "\n";
  out << "</body></html>\n";
}

}  // namespace

MergeReport merge_batch(const Manifest& manifest, const std::string& out_dir) {
  MergeReport m;
  for (const BatchSequence& s : manifest.sequences) {
    m.rows.push_back(summarise(s, fs::path(out_dir) / s.name));
    const std::string& status = m.rows.back().status;
    if (status == "done") ++m.done;
    else if (status == "failed") ++m.failed;
    else if (status == "missing") ++m.missing;
    else ++m.incomplete;  // incomplete or stale: not a result of this manifest
  }
  io::make_directory(out_dir);
  m.csv_path = (fs::path(out_dir) / "summary.csv").string();
  m.html_path = (fs::path(out_dir) / "summary.html").string();
  io::write_atomically(m.csv_path, [&](std::ostream& out) { write_csv(out, m.rows); });
  io::write_atomically(m.html_path, [&](std::ostream& out) { write_html(out, manifest, m); });
  return m;
}

}  // namespace kcgmm
