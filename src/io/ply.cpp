// PLY point clouds (http://paulbourke.net/dataformats/ply/): the x, y, z
// properties of element "vertex"; every other element and property is skipped
// (faces are ignored). ascii, binary_little_endian and binary_big_endian.
#include "io/file_util.hpp"
#include "io/frame_readers.hpp"

#include <kcgmm/core/error.hpp>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>

namespace kcgmm::io {
namespace {

enum class Format { ascii, binary_little_endian, binary_big_endian };
enum class Type { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

struct Property {
  std::string name;
  Type type = Type::float32;
  bool is_list = false;
  Type count_type = Type::uint8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

int size_of(Type t) {
  switch (t) {
    case Type::int8:
    case Type::uint8:
      return 1;
    case Type::int16:
    case Type::uint16:
      return 2;
    case Type::int32:
    case Type::uint32:
    case Type::float32:
      return 4;
    case Type::float64:
      return 8;
  }
  return 0;
}

bool parse_type(std::string_view s, Type& t) {
  if (s == "char" || s == "int8") t = Type::int8;
  else if (s == "uchar" || s == "uint8") t = Type::uint8;
  else if (s == "short" || s == "int16") t = Type::int16;
  else if (s == "ushort" || s == "uint16") t = Type::uint16;
  else if (s == "int" || s == "int32") t = Type::int32;
  else if (s == "uint" || s == "uint32") t = Type::uint32;
  else if (s == "float" || s == "float32") t = Type::float32;
  else if (s == "double" || s == "float64") t = Type::float64;
  else return false;
  return true;
}

template <class T>
T load(const unsigned char* p, bool swap) {
  unsigned char r[sizeof(T)];
  for (std::size_t b = 0; b < sizeof(T); ++b) r[b] = swap ? p[sizeof(T) - 1 - b] : p[b];
  T v;
  std::memcpy(&v, r, sizeof v);
  return v;
}

double decode(Type t, const unsigned char* p, bool swap) {
  switch (t) {
    case Type::int8:
      return double(load<std::int8_t>(p, swap));
    case Type::uint8:
      return double(load<std::uint8_t>(p, swap));
    case Type::int16:
      return double(load<std::int16_t>(p, swap));
    case Type::uint16:
      return double(load<std::uint16_t>(p, swap));
    case Type::int32:
      return double(load<std::int32_t>(p, swap));
    case Type::uint32:
      return double(load<std::uint32_t>(p, swap));
    case Type::float32:
      return double(load<float>(p, swap));
    case Type::float64:
      return load<double>(p, swap);
  }
  return 0;
}

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  int header_lines = 0;
  std::uint64_t data_offset = 0;
};

Header read_header(std::ifstream& in, const std::string& path) {
  Header h;
  std::string line;
  int number = 0;
  auto next = [&]() -> bool {
    line.clear();
    char c;
    while (in.get(c)) {
      if (c == '\n') break;
      if (line.size() > 4096) throw InputError(path, "PLY header line too long", number + 1);
      line.push_back(c);
    }
    if (!in && line.empty()) return false;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++number;
    return true;
  };
  if (!next() || line != "ply") throw InputError(path, "not a PLY file (first line must be 'ply')", 1);
  bool have_format = false;
  while (true) {
    if (number > 10000) throw InputError(path, "PLY header has no 'end_header' in 10000 lines");
    if (!next()) throw InputError(path, "PLY header ends without 'end_header'", number);
    const auto t = split_whitespace(line);
    if (t.empty()) continue;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") break;
    if (t[0] == "format") {
      if (t.size() != 3) throw InputError(path, "malformed format line '" + line + "'", number);
      if (t[1] == "ascii") h.format = Format::ascii;
      else if (t[1] == "binary_little_endian") h.format = Format::binary_little_endian;
      else if (t[1] == "binary_big_endian") h.format = Format::binary_big_endian;
      else throw InputError(path, "unknown PLY format '" + std::string(t[1]) + "'", number);
      if (t[2] != "1.0") throw InputError(path, "unsupported PLY version '" + std::string(t[2]) + "'", number);
      have_format = true;
    } else if (t[0] == "element") {
      std::int64_t count = 0;
      if (t.size() != 3 || !parse_int64(t[2], count) || count < 0)
        throw InputError(path, "malformed element line '" + line + "' (expected 'element <name> <count>')", number);
      h.elements.push_back({std::string(t[1]), std::uint64_t(count), {}});
    } else if (t[0] == "property") {
      if (h.elements.empty()) throw InputError(path, "property before any element", number);
      Property p;
      if (t.size() == 5 && t[1] == "list") {
        p.is_list = true;
        if (!parse_type(t[2], p.count_type) || !parse_type(t[3], p.type) || p.count_type == Type::float32 ||
            p.count_type == Type::float64)
          throw InputError(path, "malformed list property '" + line + "'", number);
        p.name = std::string(t[4]);
      } else if (t.size() == 3) {
        if (!parse_type(t[1], p.type))
          throw InputError(path, "unknown property type '" + std::string(t[1]) + "'", number);
        p.name = std::string(t[2]);
      } else {
        throw InputError(path, "malformed property line '" + line + "'", number);
      }
      h.elements.back().properties.push_back(p);
    } else {
      throw InputError(path, "unknown PLY header line '" + line + "'", number);
    }
  }
  if (!have_format) throw InputError(path, "PLY header has no format line");
  h.header_lines = number;
  const auto offset = in.tellg();
  if (offset < 0) throw InputError(path, "read error: " + errno_text());
  h.data_offset = std::uint64_t(offset);
  return h;
}

}  // namespace

PointSet read_ply_points(const std::string& path, const FrameReadOptions& options) {
  const std::uint64_t file_size = file_size_or_throw(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open: " + errno_text());
  const Header h = read_header(in, path);

  std::size_t vertex_index = h.elements.size();
  for (std::size_t e = 0; e < h.elements.size(); ++e)
    if (h.elements[e].name == "vertex") {
      vertex_index = e;
      break;
    }
  if (vertex_index == h.elements.size()) throw InputError(path, "PLY file has no 'element vertex'");
  const Element& vertex = h.elements[vertex_index];
  int column[3] = {-1, -1, -1};
  for (std::size_t p = 0; p < vertex.properties.size(); ++p)
    for (int c = 0; c < 3; ++c)
      if (vertex.properties[p].name == std::string(1, char('x' + c))) {
        if (vertex.properties[p].is_list)
          throw InputError(path, "vertex property " + vertex.properties[p].name + " is a list");
        column[c] = int(p);
      }
  for (int c = 0; c < 3; ++c)
    if (column[c] < 0) throw InputError(path, std::string("element vertex has no property '") + char('x' + c) + "'");
  if (vertex.count > options.limits.max_voxels)
    throw InputError(path, std::to_string(vertex.count) + " vertices exceed the limit of " +
                               std::to_string(options.limits.max_voxels));

  // Smallest bytes one vertex can take: bounds the count by the file's length
  // before anything is reserved.
  std::uint64_t min_row = 0;
  for (const Property& p : vertex.properties)
    min_row += h.format == Format::ascii ? 2 : std::uint64_t(p.is_list ? size_of(p.count_type) : size_of(p.type));
  const std::uint64_t remaining = file_size - h.data_offset;
  const bool fixed_before = [&] {
    for (std::size_t e = 0; e < vertex_index; ++e)
      for (const Property& p : h.elements[e].properties)
        if (p.is_list) return false;
    return true;
  }();
  if (h.format != Format::ascii && fixed_before && vertex.count > 0 && remaining / min_row < vertex.count)
    throw InputError(path, "truncated: " + std::to_string(vertex.count) + " vertices need at least " +
                               std::to_string(vertex.count * min_row) + " bytes, the file has " +
                               std::to_string(remaining) + " after the header");

  check_memory(path, point_bytes(vertex.count), options.limits, std::to_string(vertex.count) + " vertices");
  PointSet points;
  points.source = path;
  points.voxel_size = options.voxel_size;
  points.reserve(std::size_t(std::min<std::uint64_t>(vertex.count, remaining / std::max<std::uint64_t>(min_row, 1))));

  if (h.format == Format::ascii) {
    std::string line;
    int number = h.header_lines;
    auto next_row = [&]() {
      while (std::getline(in, line)) {
        ++number;
        if (!split_whitespace(line).empty()) return;
      }
      throw InputError(path, "truncated: the file ends before every vertex was read", number);
    };
    for (std::size_t e = 0; e < vertex_index; ++e)
      if (!h.elements[e].properties.empty())  // rows without properties: no tokens, no lines to skip
        for (std::uint64_t r = 0; r < h.elements[e].count; ++r) next_row();
    for (std::uint64_t r = 0; r < vertex.count; ++r) {
      next_row();
      const auto tokens = split_whitespace(line);
      std::size_t t = 0;
      double xyz[3] = {0, 0, 0};
      for (std::size_t p = 0; p < vertex.properties.size(); ++p) {
        const Property& prop = vertex.properties[p];
        std::int64_t items = 1;
        if (prop.is_list) {
          if (t >= tokens.size() || !parse_int64(tokens[t], items) || items < 0)
            throw InputError(path, "malformed list count in vertex " + std::to_string(r), number);
          ++t;
        }
        for (std::int64_t i = 0; i < items; ++i, ++t) {
          if (t >= tokens.size()) throw InputError(path, "vertex " + std::to_string(r) + " has too few values", number);
          double v = 0;
          if (!parse_double(tokens[t], v))
            throw InputError(path, "vertex " + std::to_string(r) + ": " + quoted(tokens[t]) + " is not a number",
                             number);
          for (int c = 0; c < 3; ++c)
            if (int(p) == column[c]) xyz[c] = v;
        }
      }
      if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
        throw InputError(path, "vertex " + std::to_string(r) + " is not finite", number);
      points.push_back(float(xyz[0]), float(xyz[1]), float(xyz[2]));
    }
    return points;
  }

  const bool swap = (h.format == Format::binary_big_endian) != (std::endian::native == std::endian::big);
  unsigned char buffer[8];
  auto read_bytes = [&](int n) {
    if (!in.read(reinterpret_cast<char*>(buffer), n))
      throw InputError(path, "truncated: the file ends before every vertex was read");
  };
  auto read_value = [&](Type t) {
    read_bytes(size_of(t));
    return decode(t, buffer, swap);
  };
  auto skip_row = [&](const Element& element, std::uint64_t row, double* xyz) {
    for (std::size_t p = 0; p < element.properties.size(); ++p) {
      const Property& prop = element.properties[p];
      if (prop.is_list) {
        const double items = read_value(prop.count_type);
        if (items < 0) throw InputError(path, "negative list length in " + element.name + " " + std::to_string(row));
        for (std::uint64_t i = 0; i < std::uint64_t(items); ++i) read_value(prop.type);
      } else {
        const double v = read_value(prop.type);
        if (xyz)
          for (int c = 0; c < 3; ++c)
            if (int(p) == column[c]) xyz[c] = v;
      }
    }
  };
  for (std::size_t e = 0; e < vertex_index; ++e) {
    // A binary row without properties takes no bytes: nothing to skip, however
    // many rows the header declares (fuzz_ply: 10^16 of them kept this loop
    // going for ever).
    if (h.elements[e].properties.empty()) continue;
    for (std::uint64_t r = 0; r < h.elements[e].count; ++r) skip_row(h.elements[e], r, nullptr);
  }
  const bool fixed_vertex = [&] {
    for (const Property& p : vertex.properties)
      if (p.is_list) return false;
    return true;
  }();
  if (fixed_vertex) {
    // Fast path: fixed-size rows, read in blocks.
    std::size_t row_size = 0, offset[3] = {0, 0, 0};
    for (std::size_t p = 0; p < vertex.properties.size(); ++p) {
      for (int c = 0; c < 3; ++c)
        if (int(p) == column[c]) offset[c] = row_size;
      row_size += std::size_t(size_of(vertex.properties[p].type));
    }
    constexpr std::size_t kRows = 4096;
    std::vector<unsigned char> block(kRows * row_size);
    for (std::uint64_t r = 0; r < vertex.count;) {
      const std::size_t rows = std::size_t(std::min<std::uint64_t>(kRows, vertex.count - r));
      if (!in.read(reinterpret_cast<char*>(block.data()), std::streamsize(rows * row_size)))
        throw InputError(path, "truncated: the file ends before every vertex was read");
      for (std::size_t b = 0; b < rows; ++b, ++r) {
        const unsigned char* row = block.data() + b * row_size;
        double xyz[3];
        for (int c = 0; c < 3; ++c)
          xyz[c] = decode(vertex.properties[std::size_t(column[c])].type, row + offset[c], swap);
        if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
          throw InputError(path, "vertex " + std::to_string(r) + " is not finite");
        points.push_back(float(xyz[0]), float(xyz[1]), float(xyz[2]));
      }
    }
    return points;
  }
  for (std::uint64_t r = 0; r < vertex.count; ++r) {
    double xyz[3] = {0, 0, 0};
    skip_row(vertex, r, xyz);
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
      throw InputError(path, "vertex " + std::to_string(r) + " is not finite");
    points.push_back(float(xyz[0]), float(xyz[1]), float(xyz[2]));
  }
  return points;
}

}  // namespace kcgmm::io
