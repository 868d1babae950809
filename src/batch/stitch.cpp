// Stitching chunks at their overlaps (stitch.hpp).
#include "batch/stitch.hpp"

#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace kcgmm::batch {

namespace {

using Json = nlohmann::ordered_json;

struct Record {
  std::string line;  // as the chunk wrote it
  Json json;
};

struct Chunk {
  std::size_t first = 0, end = 0;
  std::vector<Record> records;  // frames first..end-1
};

Chunk read_chunk(const ChunkFile& file) {
  std::ifstream in(file.poses);
  if (!in) throw InputError(file.poses, "cannot open chunk poses: " + io::errno_text());
  Chunk chunk{file.first, file.end, {}};
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object() || !j.contains("frame") || !j["frame"].is_number_integer())
      throw InputError(file.poses, "not a pose record", number);
    const long expected = static_cast<long>(file.first + chunk.records.size());
    if (j["frame"].get<long>() != expected)
      throw InputError(file.poses,
                       "frame " + std::to_string(j["frame"].get<long>()) + " where frame " + std::to_string(expected) +
                           " was expected",
                       number);
    chunk.records.push_back({std::move(line), std::move(j)});
  }
  if (chunk.records.size() != file.end - file.first)
    throw InputError(file.poses, std::to_string(chunk.records.size()) + " records for frames " +
                                     std::to_string(file.first) + "-" + std::to_string(file.end - 1) + " (" +
                                     std::to_string(file.end - file.first) + " expected)");
  return chunk;
}

// Mean distance (m) between the joints a and b have in common, b's names
// swapped left/right when `swap`; NaN when none.
double joint_distance(const Json& a, const Json& b, bool swap) {
  if (!a.contains("joints") || !b.contains("joints")) return std::numeric_limits<double>::quiet_NaN();
  const Json &ja = a["joints"], &jb = b["joints"];
  double sum = 0;
  std::size_t n = 0;
  for (auto it = jb.begin(); it != jb.end(); ++it) {
    const std::string name = swap ? swap_side(it.key()) : it.key();
    if (!ja.contains(name) || ja[name].size() != 3 || it.value().size() != 3) continue;
    double d2 = 0;
    for (int i = 0; i < 3; ++i) {
      const double d = ja[name][i].get<double>() - it.value()[i].get<double>();
      d2 += d * d;
    }
    sum += std::sqrt(d2);
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

// Renames every left_/right_ key of a name-keyed object.
void swap_keys(Json& object) {
  if (!object.is_object()) return;
  Json swapped = Json::object();
  for (auto it = object.begin(); it != object.end(); ++it) swapped[swap_side(it.key())] = it.value();
  object = std::move(swapped);
}

void relabel(Record& r) {
  for (const char* key : {"joints", "segments", "weights", "residuals"})
    if (r.json.contains(key)) swap_keys(r.json[key]);
  if (r.json.contains("quality") && r.json["quality"].contains("support")) swap_keys(r.json["quality"]["support"]);
  r.line = r.json.dump();
}

}  // namespace

StitchReport stitch_chunks(const std::vector<ChunkFile>& chunks, const std::string& out_path) {
  if (chunks.empty()) throw OptionError("stitch: no chunks");
  StitchReport report;
  io::write_atomically(out_path, [&](std::ostream& out) {
    Chunk a = read_chunk(chunks[0]);
    std::size_t from = a.first;  // a's first frame still to write
    for (std::size_t k = 1; k < chunks.size(); ++k) {
      Chunk b = read_chunk(chunks[k]);
      if (b.first <= a.first || b.first > a.end)
        throw InputError(chunks[k].poses, "chunk starts at frame " + std::to_string(b.first) + ", not within (" +
                                              std::to_string(a.first) + ", " + std::to_string(a.end) + "]");
      SeamReport seam;
      seam.chunk = k;
      seam.overlap = std::min(a.end, b.end) - b.first;
      auto at = [](Chunk& c, std::size_t frame) -> Record& { return c.records[frame - c.first]; };
      double same = 0, swapped = 0;
      std::size_t counted = 0;
      for (std::size_t f = b.first; f < b.first + seam.overlap; ++f) {
        const double s = joint_distance(at(a, f).json, at(b, f).json, false);
        const double w = joint_distance(at(a, f).json, at(b, f).json, true);
        if (std::isnan(s) || std::isnan(w)) continue;
        same += s;
        swapped += w;
        ++counted;
      }
      seam.same = counted ? same / counted : std::numeric_limits<double>::quiet_NaN();
      seam.swapped = counted ? swapped / counted : std::numeric_limits<double>::quiet_NaN();
      seam.relabelled = counted > 0 && seam.swapped < seam.same / 2;
      if (seam.relabelled) {
        for (Record& r : b.records) relabel(r);
        ++report.relabelled;
      }
      // The closest overlap frame; none comparable: B takes over after A's last frame.
      seam.seam = b.first + seam.overlap;
      seam.seam_distance = std::numeric_limits<double>::quiet_NaN();
      for (std::size_t f = std::max(b.first, from); f < b.first + seam.overlap; ++f) {
        const double d = joint_distance(at(a, f).json, at(b, f).json, false);
        if (!std::isnan(d) && !(d >= seam.seam_distance)) {
          seam.seam = f;
          seam.seam_distance = d;
        }
      }
      if (seam.overlap == 0) seam.seam = b.first;
      for (std::size_t f = from; f < seam.seam; ++f) out << at(a, f).line << "\n";
      report.frames += seam.seam - from;
      from = seam.seam;
      report.seams.push_back(seam);
      a = std::move(b);
    }
    for (std::size_t f = from; f < a.end; ++f) out << a.records[f - a.first].line << "\n";
    report.frames += a.end - from;
  });
  return report;
}

std::string describe(const StitchReport& report) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  for (const SeamReport& seam : report.seams)
    s << "chunk " << seam.chunk << ": " << seam.overlap << " overlap frames, joints " << 100 * seam.same
      << " cm apart (" << 100 * seam.swapped << " cm with left/right swapped)"
      << (seam.relabelled ? ", relabelled left<->right" : "") << "; starts at frame " << seam.seam << " ("
      << 100 * seam.seam_distance << " cm apart there)\n";
  return s.str();
}

}  // namespace kcgmm::batch
