// The batch manifest (batch.hpp): CSV rows checked in full before anything runs.
#include "io/file_util.hpp"

#include <kcgmm/batch/batch.hpp>
#include <kcgmm/core/auto_init.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace kcgmm {

namespace {

namespace fs = std::filesystem;

struct CsvRecord {
  int line = 0;  // where the record starts
  std::vector<std::string> cells;
};

// RFC 4180: fields separated by commas, optionally in double quotes (a quote
// inside doubled; commas and line breaks allowed inside). Blank lines and
// lines whose first character is '#' are skipped. Cells are trimmed of
// surrounding spaces unless quoted.
std::vector<CsvRecord> parse_csv(const std::string& text, const std::string& path) {
  std::vector<CsvRecord> records;
  std::size_t i = 0;
  int line = 1;
  while (i < text.size()) {
    if (text[i] == '\n' || text[i] == '\r') {
      if (text[i] == '\n') ++line;
      ++i;
      continue;
    }
    if (text[i] == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
      continue;
    }
    CsvRecord record;
    record.line = line;
    std::string cell;
    bool quoted = false, was_quoted = false;
    for (;; ++i) {
      if (i == text.size()) {
        if (quoted) throw InputError(path, "unterminated quoted field", record.line);
        break;
      }
      const char c = text[i];
      if (quoted) {
        if (c == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            cell += '"';
            ++i;
          } else {
            quoted = false;
          }
        } else {
          if (c == '\n') ++line;
          cell += c;
        }
        continue;
      }
      if (c == '"') {
        if (!was_quoted && cell.find_first_not_of(" \t") == std::string::npos) {
          cell.clear();
          quoted = was_quoted = true;
          continue;
        }
        throw InputError(path, "stray '\"' inside an unquoted field", line);
      }
      if (c == ',' || c == '\n' || c == '\r') {
        if (!was_quoted) {
          const auto b = cell.find_first_not_of(" \t"), e = cell.find_last_not_of(" \t");
          cell = b == std::string::npos ? std::string() : cell.substr(b, e - b + 1);
        }
        record.cells.push_back(std::move(cell));
        cell.clear();
        was_quoted = false;
        if (c == ',') continue;
        break;
      }
      if (was_quoted && c != ' ' && c != '\t') throw InputError(path, "text after a closing quote", line);
      cell += c;
    }
    records.push_back(std::move(record));
  }
  return records;
}

std::string normalise_column(std::string name) {
  for (char& c : name) c = c == '_' ? '-' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

const std::vector<std::string>& path_columns() {
  static const std::vector<std::string> names = {"frames",     "cameras", "silhouettes", "images",
                                                 "background", "init",    "truth"};
  return names;
}

using Setter = std::function<void(BatchSequence&, const std::string& value)>;

double number(const std::string& v) {
  double x = 0;
  if (!io::parse_double(v, x)) throw OptionError("'" + v + "' is not a number");
  return x;
}

long integer(const std::string& v, long min) {
  std::int64_t x = 0;
  if (!io::parse_int64(v, x) || x < min)
    throw OptionError("'" + v + "' is not an integer" + (min == 0 ? " >= 0" : min == 1 ? " >= 1" : ""));
  return static_cast<long>(x);
}

bool boolean(const std::string& v) {
  const std::string s = normalise_column(v);
  if (s == "1" || s == "true" || s == "yes") return true;
  if (s == "0" || s == "false" || s == "no") return false;
  throw OptionError("'" + v + "' is not true/false (or 1/0, yes/no)");
}

// The option columns: `kcgmm track` / `pipeline` flag names without the dashes.
const std::map<std::string, Setter>& option_columns() {
  static const std::map<std::string, Setter> setters = {
      {"m-step", [](BatchSequence& s, const std::string& v) { s.track.em.m_step = parse_m_step(v); }},
      {"max-iterations",
       [](BatchSequence& s, const std::string& v) { s.track.em.max_iterations = static_cast<int>(integer(v, 1)); }},
      {"tolerance", [](BatchSequence& s, const std::string& v) { s.track.em.tolerance = number(v); }},
      {"constraint-weight", [](BatchSequence& s, const std::string& v) { s.track.em.constraint_weight = number(v); }},
      {"joint-limit-sigma", [](BatchSequence& s, const std::string& v) { s.track.em.joint_limit_sigma = number(v); }},
      {"temporal-sigma", [](BatchSequence& s, const std::string& v) { s.track.em.temporal_sigma = number(v); }},
      {"parameter-tolerance",
       [](BatchSequence& s, const std::string& v) {
         s.track.em.parameter_tolerance = number(v);
         s.given_em.parameter_tolerance = true;
       }},
      {"outlier-weight",
       [](BatchSequence& s, const std::string& v) {
         const double w = number(v);
         if (!(w >= 0 && w < 1)) throw OptionError("expected a weight in [0, 1), got '" + v + "'");
         s.track.em.outlier_weight = w;
         s.track.em.estimate_outlier_weight = false;
         s.given_em.outlier_weight = true;
       }},
      {"acceleration", [](BatchSequence& s, const std::string& v) { s.track.em.acceleration = parse_acceleration(v); }},
      {"motion-prediction", [](BatchSequence& s, const std::string& v) { s.track.motion_prediction = number(v); }},
      {"full-fit-when-lost", [](BatchSequence& s, const std::string& v) { s.track.full_fit_when_lost = boolean(v); }},
      {"lost-min-explained",
       [](BatchSequence& s, const std::string& v) { s.track.lost_rule.min_explained = number(v); }},
      {"lost-max-limit",
       [](BatchSequence& s, const std::string& v) { s.track.lost_rule.max_limit_displacement = number(v); }},
      {"lost-min-support", [](BatchSequence& s, const std::string& v) { s.track.lost_rule.min_support = number(v); }},
      {"first", [](BatchSequence& s, const std::string& v) { s.track.first_frame = integer(v, 0); }},
      {"count", [](BatchSequence& s, const std::string& v) { s.track.max_frames = integer(v, 0); }},
      {"max-points", [](BatchSequence& s, const std::string& v) { s.read.max_points = integer(v, 0); }},
      {"voxel-size", [](BatchSequence& s, const std::string& v) { s.read.voxel_size = number(v); }},
      {"vdb-grid", [](BatchSequence& s, const std::string& v) { s.read.vdb_grid = v; }},
      {"no-calibrate", [](BatchSequence& s, const std::string& v) { s.calibrate = !boolean(v); }},
      {"init-as-given", [](BatchSequence& s, const std::string& v) { s.check_init_sides = !boolean(v); }},
      {"joint-convention",
       [](BatchSequence& s, const std::string& v) {
         if (v != "model" && v != "init") throw OptionError("expected model or init, got '" + v + "'");
         s.init_convention = v == "init";
       }},
      {"convention-frames",
       [](BatchSequence& s, const std::string& v) { s.convention_frames = static_cast<std::size_t>(integer(v, 1)); }},
      {"convention-sides",
       [](BatchSequence& s, const std::string& v) {
         if (v != "pooled" && v != "own") throw OptionError("expected pooled or own, got '" + v + "'");
         s.pool_convention_sides = v == "pooled";
       }},
      {"voxel", [](BatchSequence& s, const std::string& v) { s.carve.voxel_size = number(v); }},
      {"min-views",
       [](BatchSequence& s, const std::string& v) { s.carve.min_views = static_cast<int>(integer(v, 0)); }},
      {"grow", [](BatchSequence& s, const std::string& v) { s.carve.grow_px = static_cast<int>(integer(v, 0)); }},
      {"subject-height", [](BatchSequence& s, const std::string& v) { s.subject_height = number(v); }},
      {"relative-to", [](BatchSequence& s, const std::string& v) { s.relative_to = v; }},
      {"bounds",
       [](BatchSequence& s, const std::string& v) {
         std::vector<double> b;
         for (const auto token : io::split_whitespace(v)) b.push_back(number(std::string(token)));
         if (b.size() != 6) throw OptionError("needs 6 numbers: xmin ymin zmin xmax ymax zmax");
         Bounds out{Vec3(b[0], b[1], b[2]), Vec3(b[3], b[4], b[5])};
         if (!(out.min.array() < out.max.array()).all()) throw OptionError("every min must be below its max");
         s.bounds = out;
       }},
  };
  return setters;
}

bool valid_name(const std::string& name) {
  if (name.empty() || name == "." || name == "..") return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

}  // namespace

Manifest read_manifest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open manifest: " + io::errno_text());
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::vector<CsvRecord> records = parse_csv(buffer.str(), path);
  if (records.empty()) throw InputError(path, "empty manifest (expected a header line: name,model,frames,init,...)");

  const CsvRecord& header = records.front();
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> index;
  for (const std::string& raw : header.cells) {
    const std::string c = normalise_column(raw);
    const bool known = c == "name" || c == "model" || option_columns().count(c) ||
                       std::find(path_columns().begin(), path_columns().end(), c) != path_columns().end();
    if (!known)
      throw InputError(path,
                       "unknown column '" + raw +
                           "' (known: name, model, frames, cameras, silhouettes, images, background, init, truth, and "
                           "the track options m-step, max-iterations, tolerance, ...: see docs/batch.md)",
                       header.line);
    if (index.count(c)) throw InputError(path, "column '" + raw + "' appears twice", header.line);
    index[c] = columns.size();
    columns.push_back(c);
  }
  for (const char* required : {"name", "model"})
    if (!index.count(required))
      throw InputError(
          path,
          std::string("missing column '") + required + "' (header: " +
              [&] {
                std::string h;
                for (const auto& c : header.cells) h += (h.empty() ? "" : ",") + c;
                return h;
              }() +
              ")",
          header.line);
  if (!index.count("frames") && !index.count("cameras"))
    throw InputError(
        path, "missing column 'frames' (voxel frames) or 'cameras' (with 'silhouettes' or 'images' and 'background')",
        header.line);

  const fs::path base = fs::path(path).parent_path();
  auto resolve = [&](const std::string& p) {
    if (p.empty()) return p;
    const fs::path q(p);
    return q.is_absolute() || base.empty() ? q.lexically_normal().string() : (base / q).lexically_normal().string();
  };

  Manifest manifest;
  manifest.path = path;
  std::map<std::string, int> first_line;
  std::map<std::string, std::string> models;  // model cell -> error ("" when it resolved)
  for (std::size_t r = 1; r < records.size(); ++r) {
    const CsvRecord& record = records[r];
    const int line = record.line;
    auto fail = [&](const std::string& why) { throw InputError(path, why, line); };
    if (record.cells.size() != columns.size())
      fail(std::to_string(record.cells.size()) + " fields where the header has " + std::to_string(columns.size()));
    auto cell = [&](const char* column) -> std::string {
      const auto it = index.find(column);
      return it == index.end() ? std::string() : record.cells[it->second];
    };
    BatchSequence s;
    s.line = line;
    s.name = cell("name");
    if (!valid_name(s.name))
      fail("name '" + s.name + "' is not a folder name (letters, digits, '.', '_', '-'; not empty, '.' or '..')");
    if (const auto [it, fresh] = first_line.emplace(s.name, line); !fresh)
      fail("duplicate name '" + s.name + "' (first on line " + std::to_string(it->second) + ")");

    s.model = cell("model");
    if (s.model.empty()) fail("no model (a built-in name such as body or hand, or a model file)");
    // A model file (relative to the manifest) or a built-in name; each resolved once.
    if (const std::string as_file = resolve(s.model); fs::is_regular_file(as_file)) s.model = as_file;
    auto [model, fresh] = models.emplace(s.model, std::string());
    if (fresh) try {
        resolve_model(s.model);
      } catch (const Error& e) {
        model->second = e.what();
      }
    if (!model->second.empty()) fail("unknown model '" + cell("model") + "': " + model->second);

    s.frames = resolve(cell("frames"));
    s.cameras = resolve(cell("cameras"));
    s.silhouettes = resolve(cell("silhouettes"));
    s.images = resolve(cell("images"));
    s.background = resolve(cell("background"));
    // Empty or "auto": found from the voxels (auto_init.hpp).
    if (cell("init") != "auto") s.init = resolve(cell("init"));
    s.truth = resolve(cell("truth"));
    if (s.frames.empty() == s.cameras.empty())
      fail(s.frames.empty() ? "neither frames nor cameras given" : "both frames and cameras given: choose one");
    if (!s.frames.empty() && !(s.silhouettes.empty() && s.images.empty() && s.background.empty()))
      fail("silhouettes, images and background go with cameras, not with frames");
    if (!s.cameras.empty()) {
      if (s.silhouettes.empty() == s.images.empty())
        fail("cameras need either silhouettes or images (with background)");
      if (!s.images.empty() && s.background.empty()) fail("images need a background folder");
      if (s.images.empty() && !s.background.empty()) fail("background goes with images, not with silhouettes");
    }
    if (s.init.empty()) {
      std::string why;
      if (!supports_auto_init(resolve_model(s.model), &why))
        fail("no init, and model '" + cell("model") + "' cannot be found from the voxels (" + why + "): give an init");
    }
    for (const std::string& column : path_columns()) {
      const std::string value = cell(column.c_str());
      if (value.empty() || column == "frames" || (column == "init" && value == "auto")) continue;
      if (!fs::exists(resolve(value))) fail(column + " '" + resolve(value) + "' does not exist");
    }

    for (std::size_t c = 0; c < columns.size(); ++c) {
      s.fingerprint += columns[c] + "=" + record.cells[c] + "\n";
      const auto setter = option_columns().find(columns[c]);
      if (setter == option_columns().end() || record.cells[c].empty()) continue;
      try {
        setter->second(s, record.cells[c]);
      } catch (const Error& e) {
        fail("column '" + columns[c] + "': " + e.what());
      }
    }
    if (s.convention_frames > 1) {  // as track --convention-frames
      if (s.init.empty()) fail("convention-frames needs an init of joints (JSON lines, one record per frame)");
      if (!s.init_convention)
        fail(
            "convention-frames: measured on frames fitted from the init, so not with "
            "joint-convention model");
    }
    if (s.subject_height != 0) {  // as track --subject-height
      if (!s.init.empty()) fail("subject-height sizes the body found without an init; with an init its joints size it");
      if (!s.calibrate) fail("subject-height and no-calibrate exclude each other (it scales the model)");
      AutoInitOptions sized;
      sized.subject_height = s.subject_height;
      if (const std::string w = sized.validate(); !w.empty()) fail("column 'subject-height': " + w);
    }
    std::string why = s.track.validate();
    if (why.empty()) why = s.read.validate();
    if (why.empty()) why = s.carve.validate();
    if (!why.empty()) fail(why);
    // The frames exist and hold at least one frame file (listed, not read).
    if (!s.frames.empty()) try {
        open_frames(s.frames, s.read);
      } catch (const InputError& e) {
        fail("frames: " + std::string(e.what()));
      }
    manifest.sequences.push_back(std::move(s));
  }
  if (manifest.sequences.empty()) throw InputError(path, "no sequences (only a header)");
  return manifest;
}

}  // namespace kcgmm
