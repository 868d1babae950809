// Poses files: JSON lines of schema kcgmm.pose/1 (format: poses.hpp).
//
// Reading is strict about what it uses (types, lengths, finiteness; errors name
// the file, the line and the field) and ignores keys it does not know, so files
// from newer writers or other tools still read.
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/poses.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

namespace kcgmm {
namespace {

using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

// Pose files are small; a larger one is a mistake, not a poses file.
constexpr std::uint64_t kMaxPoseFileBytes = std::uint64_t(1) << 30;

[[noreturn]] void fail(const std::string& file, int line, const std::string& reason) {
  throw InputError(file, reason, line);
}

// "[json.exception.parse_error.101] parse error at line 1, column 5: syntax
// error ..." -> column 5 and "syntax error ...".
std::string describe_parse_error(const json::parse_error& e, int& line_in_text) {
  const std::string what = e.what();
  line_in_text = 1;
  std::size_t column = 0;
  const std::size_t at = what.find("at line ");
  std::string detail = what;
  if (at != std::string::npos) {
    line_in_text = std::atoi(what.c_str() + at + 8);
    const std::size_t col = what.find("column ", at);
    if (col != std::string::npos) column = std::size_t(std::atol(what.c_str() + col + 7));
    const std::size_t colon = what.find(": ", at);
    if (colon != std::string::npos) detail = what.substr(colon + 2);
  } else if (const std::size_t colon = what.find("] "); colon != std::string::npos) {
    detail = what.substr(colon + 2);
  }
  std::string reason = "invalid JSON";
  if (column > 0) reason += " at column " + std::to_string(column);
  return reason + ": " + detail;
}

struct Context {
  const std::string& file;
  int line;
  long frame;
  bool have_frame;
  [[noreturn]] void fail(const std::string& reason) const {
    kcgmm::fail(file, line, have_frame ? "frame " + std::to_string(frame) + ": " + reason : reason);
  }
};

double finite_number(const Context& c, const json& v, const std::string& what) {
  if (!v.is_number()) c.fail(what + " must be a number, got " + std::string(v.type_name()));
  const double d = v.get<double>();
  if (!std::isfinite(d)) c.fail(what + " is not finite");
  return d;
}

std::int64_t integer(const Context& c, const json& v, const std::string& what, std::int64_t lo, std::int64_t hi) {
  std::int64_t value = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > std::uint64_t(std::numeric_limits<std::int64_t>::max())) c.fail(what + " is out of range");
    value = std::int64_t(u);
  } else if (v.is_number_integer()) {
    value = v.get<std::int64_t>();
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9e15) c.fail(what + " must be an integer");
    value = std::int64_t(d);
  } else {
    c.fail(what + " must be an integer, got " + std::string(v.type_name()));
  }
  if (value < lo || value > hi) c.fail(what + " is out of range (" + std::to_string(value) + ")");
  return value;
}

Vec3 vec3(const Context& c, const json& v, const std::string& what) {
  if (!v.is_array() || v.size() != 3) c.fail(what + " must be [x, y, z] (3 numbers)");
  return Vec3(finite_number(c, v[0], what + "[0]"), finite_number(c, v[1], what + "[1]"),
              finite_number(c, v[2], what + "[2]"));
}

const json& object_member(const Context& c, const json& object, const char* key) {
  const json& v = object.at(key);
  if (!v.is_object()) c.fail(std::string("\"") + key + "\" must be an object, got " + v.type_name());
  return v;
}

// Present and not null.
bool has(const json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && !it->is_null();
}

PoseRecord record_from_json(const json& j, const std::string& file, int line) {
  Context c{file, line, 0, false};
  if (!j.is_object()) c.fail(std::string("a pose record must be a JSON object, got ") + j.type_name());
  PoseRecord r;
  if (has(j, "schema")) {
    const json& s = j.at("schema");
    if (!s.is_string()) c.fail("\"schema\" must be a string");
    if (s.get<std::string>() != kPoseSchema)
      c.fail("unsupported schema \"" + s.get<std::string>() + "\" (expected \"" + kPoseSchema + "\")");
  }
  if (!has(j, "frame")) c.fail("missing \"frame\"");
  r.frame = long(integer(c, j.at("frame"), "\"frame\"", LONG_MIN, LONG_MAX));
  c.frame = r.frame;
  c.have_frame = true;
  if (has(j, "time")) r.time = finite_number(c, j.at("time"), "\"time\"");
  if (has(j, "model")) {
    if (!j.at("model").is_string()) c.fail("\"model\" must be a string");
    r.model = j.at("model").get<std::string>();
  }
  if (has(j, "joints"))
    for (const auto& [name, v] : object_member(c, j, "joints").items()) r.joints[name] = vec3(c, v, "joints." + name);
  if (has(j, "segments")) {
    for (const auto& [name, v] : object_member(c, j, "segments").items()) {
      const std::string what = "segments." + name;
      if (!v.is_object()) c.fail(what + " must be an object {\"center\": [x, y, z], \"rotation\": [9 numbers]}");
      SegmentRecord s;
      if (!has(v, "center")) c.fail(what + " has no \"center\"");
      s.center = vec3(c, v.at("center"), what + ".center");
      if (!has(v, "rotation")) c.fail(what + " has no \"rotation\"");
      const json& rot = v.at("rotation");
      if (!rot.is_array() || rot.size() != 9)
        c.fail(what + ".rotation must be 9 numbers (row-major 3x3), got " +
               (rot.is_array() ? std::to_string(rot.size()) + " values" : std::string(rot.type_name())));
      for (int k = 0; k < 9; ++k)
        s.rotation(k / 3, k % 3) = finite_number(c, rot[k], what + ".rotation[" + std::to_string(k) + "]");
      r.segments[name] = s;
    }
  }
  if (has(j, "weights"))
    for (const auto& [name, v] : object_member(c, j, "weights").items()) {
      const double w = finite_number(c, v, "weights." + name);
      if (w < 0) c.fail("weights." + name + " is negative");
      r.weights[name] = w;
    }
  if (has(j, "iterations")) r.iterations = int(integer(c, j.at("iterations"), "\"iterations\"", 0, INT_MAX));
  if (has(j, "converged")) {
    if (!j.at("converged").is_boolean()) c.fail("\"converged\" must be true or false");
    r.converged = j.at("converged").get<bool>();
  }
  if (has(j, "objective")) r.objective = finite_number(c, j.at("objective"), "\"objective\"");
  if (has(j, "seconds")) r.seconds = finite_number(c, j.at("seconds"), "\"seconds\"");
  if (has(j, "residuals"))
    for (const auto& [name, v] : object_member(c, j, "residuals").items()) {
      const std::string what = "residuals." + name;
      if (!v.is_object()) c.fail(what + " must be an object {\"position\": m, \"axis\": x}");
      JointResidual res;
      if (has(v, "position")) res.position = finite_number(c, v.at("position"), what + ".position");
      if (has(v, "axis")) res.axis = finite_number(c, v.at("axis"), what + ".axis");
      r.residuals[name] = res;
    }
  if (has(j, "warnings")) {
    const json& w = j.at("warnings");
    if (!w.is_array()) c.fail("\"warnings\" must be an array of strings");
    for (const json& s : w) {
      if (!s.is_string()) c.fail("\"warnings\" must be an array of strings");
      r.warnings.push_back(s.get<std::string>());
    }
  }
  if (has(j, "empty")) {
    if (!j.at("empty").is_boolean()) c.fail("\"empty\" must be true or false");
    r.empty = j.at("empty").get<bool>();
  }
  if (has(j, "recovered")) {
    if (!j.at("recovered").is_boolean()) c.fail("\"recovered\" must be true or false");
    r.recovered = j.at("recovered").get<bool>();
  }
  if (has(j, "searched")) {
    if (!j.at("searched").is_boolean()) c.fail("\"searched\" must be true or false");
    r.searched = j.at("searched").get<bool>();
  }
  if (has(j, "recovery")) {
    if (!j.at("recovery").is_string()) c.fail("\"recovery\" must be a string");
    r.recovery = j.at("recovery").get<std::string>();
  }
  if (has(j, "filter")) {
    if (!j.at("filter").is_string()) c.fail("\"filter\" must be a string");
    r.filter = j.at("filter").get<std::string>();
  }
  if (has(j, "points")) r.points = long(integer(c, j.at("points"), "\"points\"", 0, LONG_MAX));
  if (has(j, "source")) {
    if (!j.at("source").is_string()) c.fail("\"source\" must be a string");
    r.source = j.at("source").get<std::string>();
  }
  if (has(j, "quality")) {
    const json& qj = object_member(c, j, "quality");
    QualityRecord q;
    const auto number = [&](const char* key, double& out) {
      if (has(qj, key)) out = finite_number(c, qj.at(key), std::string("quality.") + key);
    };
    number("explained", q.explained);
    number("explained_within", q.explained_within);
    number("log_likelihood_per_point", q.log_likelihood_per_point);
    if (has(qj, "outlier_weight"))
      q.outlier_weight = finite_number(c, qj.at("outlier_weight"), "quality.outlier_weight");
    if (has(qj, "outlier_share")) q.outlier_share = finite_number(c, qj.at("outlier_share"), "quality.outlier_share");
    if (has(qj, "support"))
      for (const auto& [name, v] : object_member(c, qj, "support").items()) {
        const std::string what = "quality.support." + name;
        if (!v.is_object()) c.fail(what + " must be an object {\"points\": n, \"expected\": n}");
        SegmentSupport sup;
        if (has(v, "points")) sup.points = finite_number(c, v.at("points"), what + ".points");
        if (has(v, "expected")) sup.expected = finite_number(c, v.at("expected"), what + ".expected");
        q.support[name] = sup;
      }
    if (has(qj, "limit")) {
      const json& lj = object_member(c, qj, "limit");
      for (const auto& [key, out] :
           {std::pair<const char*, std::string*>{"joint", &q.limit_joint}, {"angle", &q.limit_angle}})
        if (has(lj, key)) {
          if (!lj.at(key).is_string()) c.fail(std::string("quality.limit.") + key + " must be a string");
          *out = lj.at(key).get<std::string>();
        }
      if (has(lj, "excess_deg")) q.limit_excess_deg = finite_number(c, lj.at("excess_deg"), "quality.limit.excess_deg");
      if (has(lj, "displacement"))
        q.limit_displacement = finite_number(c, lj.at("displacement"), "quality.limit.displacement");
    }
    if (has(qj, "lost")) {
      if (!qj.at("lost").is_boolean()) c.fail("quality.lost must be true or false");
      q.lost = qj.at("lost").get<bool>();
    }
    if (has(qj, "lost_reason")) {
      if (!qj.at("lost_reason").is_string()) c.fail("quality.lost_reason must be a string");
      q.lost_reason = qj.at("lost_reason").get<std::string>();
    }
    r.quality = std::move(q);
  }
  return r;
}

[[noreturn]] void not_finite(const PoseRecord& r, const std::string& what) {
  throw Error("pose record of frame " + std::to_string(r.frame) + ": " + what + " is not finite");
}

ordered_json vec_json(const PoseRecord& r, const Vec3& v, const std::string& what) {
  if (!v.allFinite()) not_finite(r, what);
  return ordered_json::array({v.x(), v.y(), v.z()});
}

std::string read_text(const std::string& path) {
  const std::uint64_t size = io::file_size_or_throw(path);
  if (size > kMaxPoseFileBytes)
    throw InputError(path, "file of " + std::to_string(size) + " bytes is too large for a poses file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open: " + io::errno_text());
  std::string text(size, '\0');
  in.read(text.data(), std::streamsize(size));
  if (std::uint64_t(in.gcount()) != size) throw InputError(path, "read error: " + io::errno_text());
  return text;
}

bool blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char ch) { return std::isspace(ch); });
}

}  // namespace

std::string to_json_line(const PoseRecord& r) {
  ordered_json j;
  j["schema"] = kPoseSchema;
  j["frame"] = r.frame;
  if (r.time) {
    if (!std::isfinite(*r.time)) not_finite(r, "time");
    j["time"] = *r.time;
  }
  if (!r.model.empty()) j["model"] = r.model;
  ordered_json joints = ordered_json::object();
  for (const auto& [name, p] : r.joints) joints[name] = vec_json(r, p, "joint " + name);
  j["joints"] = std::move(joints);
  ordered_json segments = ordered_json::object();
  for (const auto& [name, s] : r.segments) {
    if (!s.rotation.allFinite()) not_finite(r, "rotation of segment " + name);
    ordered_json rotation = ordered_json::array();
    for (int k = 0; k < 9; ++k) rotation.push_back(s.rotation(k / 3, k % 3));
    segments[name] = {{"center", vec_json(r, s.center, "centre of segment " + name)}, {"rotation", rotation}};
  }
  j["segments"] = std::move(segments);
  if (!r.weights.empty()) {
    ordered_json weights = ordered_json::object();
    for (const auto& [name, w] : r.weights) {
      if (!std::isfinite(w)) not_finite(r, "weight of " + name);
      weights[name] = w;
    }
    j["weights"] = std::move(weights);
  }
  const bool estimate = r.iterations.has_value();
  if (r.iterations) j["iterations"] = *r.iterations;
  if (r.converged) j["converged"] = *r.converged;
  // A non-finite diagnostic cannot be JSON; it is left out rather than failing a run.
  if (r.objective && std::isfinite(*r.objective)) j["objective"] = *r.objective;
  if (r.seconds && std::isfinite(*r.seconds)) j["seconds"] = *r.seconds;
  if (!r.residuals.empty()) {
    ordered_json residuals = ordered_json::object();
    for (const auto& [name, res] : r.residuals) {
      if (!std::isfinite(res.position) || !std::isfinite(res.axis)) not_finite(r, "residual of joint " + name);
      residuals[name] = {{"position", res.position}, {"axis", res.axis}};
    }
    j["residuals"] = std::move(residuals);
  }
  if (estimate || !r.warnings.empty()) j["warnings"] = r.warnings;
  if (estimate || r.empty) j["empty"] = r.empty;
  if (estimate || r.recovered) j["recovered"] = r.recovered;
  if (r.searched) j["searched"] = true;
  if (!r.recovery.empty()) j["recovery"] = r.recovery;
  if (r.points) j["points"] = *r.points;
  if (!r.source.empty()) j["source"] = r.source;
  if (!r.filter.empty()) j["filter"] = r.filter;
  if (r.quality) {
    const QualityRecord& q = *r.quality;
    // Diagnostics: a non-finite value is left out rather than failing a run.
    ordered_json qj;
    const auto put = [&](const char* key, double v) {
      if (std::isfinite(v)) qj[key] = v;
    };
    put("explained", q.explained);
    put("explained_within", q.explained_within);
    put("log_likelihood_per_point", q.log_likelihood_per_point);
    if (q.outlier_weight) put("outlier_weight", *q.outlier_weight);
    if (q.outlier_share) put("outlier_share", *q.outlier_share);
    ordered_json support = ordered_json::object();
    for (const auto& [name, sup] : q.support) support[name] = {{"points", sup.points}, {"expected", sup.expected}};
    qj["support"] = std::move(support);
    if (!q.limit_joint.empty())
      qj["limit"] = {{"joint", q.limit_joint},
                     {"angle", q.limit_angle},
                     {"excess_deg", q.limit_excess_deg},
                     {"displacement", q.limit_displacement}};
    qj["lost"] = q.lost;
    if (!q.lost_reason.empty()) qj["lost_reason"] = q.lost_reason;
    j["quality"] = std::move(qj);
  }
  return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
}

PoseRecord parse_pose_json(const std::string& text, const std::string& file, int line) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    int line_in_text = 1;
    const std::string reason = describe_parse_error(e, line_in_text);
    const bool multi_line = text.find('\n') != std::string::npos;
    const int where = line > 0 ? line + line_in_text - 1 : (multi_line ? line_in_text : 0);
    fail(file, where, reason);
  } catch (const json::exception& e) {
    // e.g. out_of_range.406 "number overflow parsing '1e999'": not finite.
    std::string what = e.what();
    if (const std::size_t b = what.find("] "); b != std::string::npos) what = what.substr(b + 2);
    fail(file, line, "invalid JSON: " + what);
  }
  return record_from_json(j, file, line);
}

std::vector<PoseRecord> read_poses(const std::string& path) {
  io::file_size_or_throw(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open: " + io::errno_text());
  std::vector<PoseRecord> records;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (blank(text)) continue;
    try {
      records.push_back(parse_pose_json(text, path, line));
    } catch (const InputError& e) {
      if (in.eof() && !records.empty()) {  // the last line, without its newline: torn
        std::fprintf(stderr, "kcgmm: warning: %s:%d: torn last line left out (%s)\n", path.c_str(), line,
                     e.reason().c_str());
        break;
      }
      // A pretty-printed object is one record over many lines, not JSON lines.
      if (e.reason().rfind("invalid JSON", 0) == 0 && e.reason().find("end of input") != std::string::npos)
        throw InputError(path, e.reason() + " (a poses file holds one JSON object per line)", line);
      throw;
    }
  }
  if (in.bad()) throw InputError(path, "read error: " + io::errno_text());
  return records;
}

PoseRecord read_pose_file(const std::string& path) {
  const std::string text = read_text(path);
  if (blank(text)) throw InputError(path, "empty file (expected a JSON pose object)");
  try {
    return parse_pose_json(text, path, 0);
  } catch (const InputError& whole) {
    // JSON lines: the first non-blank line on its own.
    std::istringstream lines(text);
    std::string first;
    int line = 0;
    while (std::getline(lines, first)) {
      ++line;
      if (!blank(first)) break;
    }
    if (!first.empty() && first.back() == '\r') first.pop_back();
    if (first.size() < text.size() && json::accept(first)) return parse_pose_json(first, path, line);
    throw;
  }
}

void write_pose_file(const std::string& path, const PoseRecord& record) {
  const std::string line = to_json_line(record);
  io::write_atomically(path, [&](std::ostream& out) { out << line << '\n'; });
}

PoseWriter::PoseWriter(const std::string& path, Mode mode) : path_(path) {
  std::error_code ec;
  if (mode == Mode::create && std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "exists: pass --force to overwrite it (or --resume to continue it with kcgmm track)");
  out_.open(path, std::ios::binary | (mode == Mode::append ? std::ios::app : std::ios::trunc));
  if (!out_) throw InputError(path, "cannot open for writing: " + io::errno_text());
}

std::string PoseWriter::write(const PoseRecord& record) {
  std::string line = to_json_line(record);
  out_ << line << '\n';
  out_.flush();
  if (!out_) throw InputError(path_, "write failed (disk full?)");
  return line;
}

PoseRecord make_record(const Model& model, const Pose& pose, long frame) {
  if (pose.components.size() != model.segments.size())
    throw Error("make_record: pose has " + std::to_string(pose.components.size()) + " components, model '" +
                model.name + "' has " + std::to_string(model.segments.size()) + " segments");
  PoseRecord r;
  r.frame = frame;
  r.model = model.name;
  r.joints = named_points(model, pose);
  for (int i = 0; i < model.num_segments(); ++i) {
    const ComponentState& c = pose.components[i];
    r.segments[model.segments[i].name] = SegmentRecord{c.mu, c.R};
    r.weights[model.segments[i].name] = c.pi;
  }
  return r;
}

Pose pose_from_record(const Model& model, const PoseRecord& record, const std::string& file) {
  const int line = 0;
  const std::string prefix = "frame " + std::to_string(record.frame) + ": ";
  Pose pose;
  pose.components.resize(model.segments.size());
  for (int i = 0; i < model.num_segments(); ++i) {
    const std::string& name = model.segments[i].name;
    const auto it = record.segments.find(name);
    if (it == record.segments.end())
      fail(file, line,
           prefix + "segment '" + name + "' of model '" + model.name + "' is missing from the pose record" +
               (record.segments.empty() ? " (the record has no segments)" : ""));
    const SegmentRecord& s = it->second;
    if (!s.center.allFinite() || !s.rotation.allFinite())
      fail(file, line, prefix + "segment '" + name + "' is not finite");
    if (!so3::is_rotation(s.rotation, 1e-4)) {
      std::ostringstream why;
      why << prefix << "segment '" << name << "': rotation is not a rotation matrix (|R^T R - I| max "
          << (s.rotation.transpose() * s.rotation - Mat3::Identity()).cwiseAbs().maxCoeff() << ", det "
          << s.rotation.determinant() << "; tolerance 1e-4)";
      fail(file, line, why.str());
    }
    pose.components[i].mu = s.center;
    // A record the tracker wrote holds a rotation to rounding: kept bit for bit,
    // so that a resumed run continues exactly where the cut one stopped.
    pose.components[i].R = so3::is_rotation(s.rotation, 1e-12) ? s.rotation : so3::project(s.rotation);
  }
  double total = 0;
  if (!record.weights.empty()) {
    for (int i = 0; i < model.num_segments(); ++i) {
      const std::string& name = model.segments[i].name;
      const auto it = record.weights.find(name);
      if (it == record.weights.end()) fail(file, line, prefix + "weights has no entry for segment '" + name + "'");
      if (!std::isfinite(it->second) || it->second < 0)
        fail(file, line, prefix + "weight of segment '" + name + "' must be finite and >= 0");
      pose.components[i].pi = it->second;
      total += it->second;
    }
    if (!(total > 0)) fail(file, line, prefix + "weights sum to zero");
  } else {
    for (int i = 0; i < model.num_segments(); ++i) {
      pose.components[i].pi = model.segments[i].shape.volume();
      total += pose.components[i].pi;
    }
    if (!(total > 0) || !std::isfinite(total)) fail(file, line, prefix + "model segments have no volume");
  }
  if (std::abs(total - 1) > 1e-12)  // the tracker's own weights sum to 1 to rounding: kept as they are
    for (auto& c : pose.components) c.pi /= total;
  return pose;
}

}  // namespace kcgmm
