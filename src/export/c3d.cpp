// C3D writer and reader (layout in c3d.hpp).
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/export/c3d.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <tuple>

namespace kcgmm {

namespace {

constexpr std::size_t kBlock = 512;
constexpr int kIntel = 84;

// Little-endian appends (the writer runs on x86-64; the byte order is spelled
// out so that the file does not depend on the host).
void put_u8(std::vector<unsigned char>& b, int v) { b.push_back(static_cast<unsigned char>(v & 0xff)); }
void put_i16(std::vector<unsigned char>& b, int v) {
  put_u8(b, v);
  put_u8(b, v >> 8);
}
void put_f32(std::vector<unsigned char>& b, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) put_u8(b, static_cast<int>(u >> (8 * i)));
}
void set_i16(std::vector<unsigned char>& b, std::size_t at, int v) {
  b[at] = static_cast<unsigned char>(v & 0xff);
  b[at + 1] = static_cast<unsigned char>((v >> 8) & 0xff);
}
void set_f32(std::vector<unsigned char>& b, std::size_t at, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<unsigned char>(u >> (8 * i));
}

// The parameter section: groups and parameters, each entry's "offset to the
// next" patched when the next one starts (0 for the last).
class ParameterWriter {
 public:
  void group(int id, const std::string& name, const std::string& description) {
    start_entry();
    put_u8(bytes_, static_cast<int>(name.size()));
    put_u8(bytes_, -id);
    bytes_.insert(bytes_.end(), name.begin(), name.end());
    open_offset();
    put_u8(bytes_, static_cast<int>(description.size()));
    bytes_.insert(bytes_.end(), description.begin(), description.end());
  }
  void int16(int group, const std::string& name, const std::vector<int>& values, bool scalar = true) {
    header(group, name, 2, scalar ? std::vector<int>{} : std::vector<int>{static_cast<int>(values.size())});
    for (int v : values) put_i16(bytes_, v);
    footer();
  }
  void float32(int group, const std::string& name, float value) {
    header(group, name, 4, {});
    put_f32(bytes_, value);
    footer();
  }
  // A char array of `width` × count, each string padded with spaces.
  void strings(int group, const std::string& name, const std::vector<std::string>& values, int width) {
    header(group, name, -1, {width, static_cast<int>(values.size())});
    for (const std::string& v : values) {
      std::string padded = v.substr(0, static_cast<std::size_t>(width));
      padded.resize(static_cast<std::size_t>(width), ' ');
      bytes_.insert(bytes_.end(), padded.begin(), padded.end());
    }
    footer();
  }
  void text(int group, const std::string& name, const std::string& value) {
    header(group, name, -1, {static_cast<int>(value.size())});
    bytes_.insert(bytes_.end(), value.begin(), value.end());
    footer();
  }
  std::vector<unsigned char> finish() {
    if (offset_at_) set_i16(bytes_, *offset_at_, 0);  // the last entry
    return bytes_;
  }

 private:
  void start_entry() {
    if (offset_at_) set_i16(bytes_, *offset_at_, static_cast<int>(bytes_.size() - *offset_at_));
  }
  void open_offset() {
    offset_at_ = bytes_.size();
    put_i16(bytes_, 0);
  }
  void header(int group, const std::string& name, int type, const std::vector<int>& dimensions) {
    start_entry();
    put_u8(bytes_, static_cast<int>(name.size()));
    put_u8(bytes_, group);
    bytes_.insert(bytes_.end(), name.begin(), name.end());
    open_offset();
    put_u8(bytes_, type);
    put_u8(bytes_, static_cast<int>(dimensions.size()));
    for (int d : dimensions) put_u8(bytes_, d);
  }
  void footer() { put_u8(bytes_, 0); }  // no description

  std::vector<unsigned char> bytes_;
  std::optional<std::size_t> offset_at_;
};

}  // namespace

void write_c3d(const std::string& path, const MarkerTrajectories& markers, const ExportOptions& options) {
  throw_if_invalid(options.validate());
  const std::size_t frames = markers.timeline.rows(), points = markers.names.size();
  if (frames > 65535)
    throw OptionError("C3D holds at most 65535 frames (16-bit header words), got " + std::to_string(frames));
  if (points > 32767) throw OptionError("C3D holds at most 32767 points, got " + std::to_string(points));
  constexpr int kLabelWidth = 32;
  const float scale = -1.0f;  // negative: float data
  const float rate = static_cast<float>(markers.timeline.rate);
  const double unit = options.millimetres ? 1000.0 : 1.0;

  const std::size_t segments = markers.segments.size();
  if (segments > 32767) throw OptionError("C3D holds at most 32767 rotations, got " + std::to_string(segments));
  // Point data blocks, then (ROTATION:DATA_START) the segment poses.
  const std::size_t point_blocks = (frames * points * 16 + kBlock - 1) / kBlock;

  // Parameters first, with DATA_START patched once their size is known.
  auto parameters = [&](int data_start) {
    ParameterWriter p;
    p.group(1, "POINT", "3D points");
    p.int16(1, "USED", {static_cast<int>(points)});
    p.int16(1, "FRAMES", {static_cast<int>(frames)});  // written as 16 bits; read unsigned above 32767
    p.int16(1, "DATA_START", {data_start});
    p.float32(1, "SCALE", scale);
    p.float32(1, "RATE", rate);
    p.text(1, "UNITS", options.millimetres ? "mm" : "m");
    p.strings(1, "LABELS", markers.names, kLabelWidth);
    p.strings(1, "DESCRIPTIONS", std::vector<std::string>(points, "kcgmm joint or site"), kLabelWidth);
    p.group(2, "ANALOG", "analog channels");
    p.int16(2, "USED", {0});
    p.float32(2, "RATE", rate);
    p.group(3, "TRIAL", "trial");
    p.int16(3, "ACTUAL_START_FIELD", {1, 0}, false);
    p.int16(3, "ACTUAL_END_FIELD", {static_cast<int>(frames & 0xffff), static_cast<int>(frames >> 16)}, false);
    if (segments) {
      p.group(4, "ROTATION", "segment poses: 4x4 matrices");
      p.int16(4, "USED", {static_cast<int>(segments)});
      p.int16(4, "FRAMES", {static_cast<int>(frames)});
      p.int16(4, "DATA_START", {data_start + static_cast<int>(point_blocks)});
      p.int16(4, "RATIO", {1});  // one pose per point frame
      p.float32(4, "RATE", rate);
      p.strings(4, "LABELS", markers.segments, kLabelWidth);
      p.strings(4, "DESCRIPTIONS", std::vector<std::string>(segments, "kcgmm segment: world from segment"),
                kLabelWidth);
    }
    return p.finish();
  };
  std::vector<unsigned char> body = parameters(0);
  const std::size_t parameter_blocks = (4 + body.size() + kBlock - 1) / kBlock;
  const int data_start = static_cast<int>(2 + parameter_blocks);
  body = parameters(data_start);

  std::vector<unsigned char> file(kBlock, 0);
  file[0] = 2;
  file[1] = 0x50;
  set_i16(file, 2, static_cast<int>(points));
  set_i16(file, 4, 0);
  set_i16(file, 6, 1);
  set_i16(file, 8, static_cast<int>(frames));
  set_i16(file, 10, 0);
  set_f32(file, 12, scale);
  set_i16(file, 16, data_start);
  set_i16(file, 18, 0);
  set_f32(file, 20, rate);
  // Parameter section header, the entries, padded to whole blocks.
  file.push_back(0x01);
  file.push_back(0x50);
  file.push_back(static_cast<unsigned char>(parameter_blocks));
  file.push_back(kIntel);
  file.insert(file.end(), body.begin(), body.end());
  file.resize(static_cast<std::size_t>(data_start - 1) * kBlock, 0);
  for (std::size_t row = 0; row < frames; ++row)
    for (const Vec3& p : markers.positions[row]) {
      if (!p.allFinite()) {
        for (int a = 0; a < 3; ++a) put_f32(file, 0.0f);
        put_f32(file, -1.0f);
        continue;
      }
      for (int a = 0; a < 3; ++a) put_f32(file, static_cast<float>(unit * p[a]));
      put_f32(file, 0.0f);
    }
  file.resize((file.size() + kBlock - 1) / kBlock * kBlock, 0);
  // ROTATION: per frame and segment the 4x4 [R t; 0 0 0 1] column by column
  // (t in the point units), then a residual (−1 and zeros for a gap).
  if (segments) {
    if (file.size() != static_cast<std::size_t>(data_start - 1 + point_blocks) * kBlock)
      throw std::logic_error("write_c3d: ROTATION:DATA_START does not follow the point data");
    for (std::size_t row = 0; row < frames; ++row)
      for (std::size_t k = 0; k < segments; ++k) {
        const Mat3& R = markers.segment_rotations[row][k];
        const Vec3& t = markers.segment_centers[row][k];
        const bool gap = !R.allFinite() || !t.allFinite();
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) {
            double v = r == 3 ? (c == 3 ? 1.0 : 0.0) : c < 3 ? R(r, c) : unit * t[r];
            if (gap) v = 0;
            put_f32(file, static_cast<float>(v));
          }
        put_f32(file, gap ? -1.0f : 0.0f);
      }
    file.resize((file.size() + kBlock - 1) / kBlock * kBlock, 0);
  }
  io::write_atomically(path, [&](std::ostream& s) {
    s.write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
  });
}

namespace {

struct Reader {
  const std::string& path;
  const std::vector<unsigned char>& bytes;
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path, "C3D: " + what); }
  void need(std::size_t at, std::size_t n) const {
    if (at + n > bytes.size()) fail("truncated at byte " + std::to_string(at));
  }
  int u8(std::size_t at) const {
    need(at, 1);
    return bytes[at];
  }
  int i8(std::size_t at) const { return static_cast<signed char>(u8(at)); }
  int i16(std::size_t at) const {
    need(at, 2);
    return static_cast<std::int16_t>(bytes[at] | (bytes[at + 1] << 8));
  }
  int u16(std::size_t at) const {
    need(at, 2);
    return bytes[at] | (bytes[at + 1] << 8);
  }
  float f32(std::size_t at) const {
    need(at, 4);
    std::uint32_t u = 0;
    for (int i = 0; i < 4; ++i) u |= std::uint32_t(bytes[at + i]) << (8 * i);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
};

}  // namespace

C3dFile read_c3d(const std::string& path) {
  const std::uint64_t size = io::file_size_or_throw(path);
  if (size > (std::uint64_t(1) << 31)) throw InputError(path, "C3D: file too large");
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes(size);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (!in) throw InputError(path, "read error");
  const Reader r{path, bytes};
  if (r.u8(1) != 0x50) r.fail("byte 2 is not 0x50: not a C3D file");
  const std::size_t parameters = static_cast<std::size_t>(r.u8(0) - 1) * kBlock;
  if (r.u8(parameters + 3) != kIntel)
    r.fail("processor type " + std::to_string(r.u8(parameters + 3)) + " (only Intel, 84, is read)");
  C3dFile c3d;
  std::map<int, std::string> groups;
  std::vector<std::tuple<int, std::string, C3dFile::Parameter>> entries;
  std::size_t at = parameters + 4;
  for (;;) {
    const int length = std::abs(r.i8(at));
    const int id = r.i8(at + 1);
    if (length == 0) break;
    r.need(at + 2, static_cast<std::size_t>(length));
    const std::string name(bytes.begin() + static_cast<std::ptrdiff_t>(at + 2),
                           bytes.begin() + static_cast<std::ptrdiff_t>(at + 2 + length));
    const std::size_t offset_at = at + 2 + static_cast<std::size_t>(length);
    const int next = r.i16(offset_at);
    if (id < 0) {
      groups[-id] = name;
    } else {
      C3dFile::Parameter p;
      p.type = r.i8(offset_at + 2);
      const int dims = r.u8(offset_at + 3);
      std::size_t count = 1;
      for (int d = 0; d < dims; ++d) {
        p.dimensions.push_back(r.u8(offset_at + 4 + static_cast<std::size_t>(d)));
        count *= static_cast<std::size_t>(p.dimensions.back());
      }
      const std::size_t data = offset_at + 4 + static_cast<std::size_t>(dims);
      const std::size_t n = count * static_cast<std::size_t>(std::abs(p.type));
      r.need(data, n);
      p.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(data),
                    bytes.begin() + static_cast<std::ptrdiff_t>(data + n));
      entries.emplace_back(id, name, std::move(p));
    }
    if (next == 0) break;
    if (next < 0) r.fail("negative parameter offset at byte " + std::to_string(offset_at));
    at = offset_at + static_cast<std::size_t>(next);
  }
  for (auto& [id, name, p] : entries) {
    if (!groups.count(id)) r.fail("parameter " + name + " of an undefined group " + std::to_string(id));
    c3d.parameters[groups[id] + ":" + name] = std::move(p);
  }
  auto parameter = [&](const std::string& key) -> const C3dFile::Parameter& {
    auto it = c3d.parameters.find(key);
    if (it == c3d.parameters.end()) r.fail("missing parameter " + key);
    return it->second;
  };
  auto number = [&](const C3dFile::Parameter& p, std::size_t i = 0) -> double {
    const Reader local{path, p.data};
    if (p.type == 2) return local.u16(2 * i);
    if (p.type == 4) return local.f32(4 * i);
    r.fail("parameter is not a number");
  };
  const std::size_t points = static_cast<std::size_t>(number(parameter("POINT:USED")));
  const std::size_t frames = static_cast<std::size_t>(number(parameter("POINT:FRAMES")));
  const std::size_t data_start = static_cast<std::size_t>(number(parameter("POINT:DATA_START")));
  const double scale = number(parameter("POINT:SCALE"));
  c3d.rate = number(parameter("POINT:RATE"));
  c3d.first_frame = r.u16(6);
  const C3dFile::Parameter& units = parameter("POINT:UNITS");
  c3d.units.assign(units.data.begin(), units.data.end());
  while (!c3d.units.empty() && c3d.units.back() == ' ') c3d.units.pop_back();
  const C3dFile::Parameter& labels = parameter("POINT:LABELS");
  if (labels.dimensions.size() != 2 || static_cast<std::size_t>(labels.dimensions[1]) < points)
    r.fail("POINT:LABELS has fewer labels than POINT:USED");
  for (std::size_t k = 0; k < points; ++k) {
    const std::size_t width = static_cast<std::size_t>(labels.dimensions[0]);
    std::string label(labels.data.begin() + static_cast<std::ptrdiff_t>(k * width),
                      labels.data.begin() + static_cast<std::ptrdiff_t>((k + 1) * width));
    while (!label.empty() && label.back() == ' ') label.pop_back();
    c3d.labels.push_back(label);
  }
  const bool floats = scale < 0;
  const std::size_t word = floats ? 4 : 2;
  std::size_t p = (data_start - 1) * kBlock;
  r.need(p, frames * points * 4 * word);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c3d.points.assign(frames, std::vector<Vec3>(points, Vec3::Constant(nan)));
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t k = 0; k < points; ++k, p += 4 * word) {
      const auto value = [&](int i) { return floats ? double(r.f32(p + 4 * i)) : r.i16(p + 2 * i) * scale; };
      if (value(3) < 0) continue;
      c3d.points[f][k] = Vec3(value(0), value(1), value(2));
    }
  return c3d;
}

}  // namespace kcgmm
