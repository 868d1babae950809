// Per-camera footage from PNG folders or video files (footage.hpp).
#include "io/file_util.hpp"

#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/video.hpp>
#include <kcgmm/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>

namespace kcgmm {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return parts;
}

std::vector<std::pair<std::string, std::string>> parse_pairs(const std::string& text, const std::string& option) {
  std::vector<std::pair<std::string, std::string>> pairs;
  if (text.empty()) return pairs;
  std::set<std::string> seen;
  for (const std::string& item : split(text, ',')) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw OptionError(option + ": \"" + item + "\" is not NAME=VALUE");
    const std::string key = item.substr(0, eq);
    if (!seen.insert(key).second) throw OptionError(option + ": \"" + key + "\" is given twice");
    pairs.emplace_back(key, item.substr(eq + 1));
  }
  return pairs;
}

std::vector<std::string> png_files(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file() && io::lower_extension(entry.path().string()) == ".png")
      names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end(), io::natural_less);  // footage.hpp: natural order, as the frames'
  return names;
}

// The video DIR/<file>.<ext> for any of the video extensions, if one exists
// (refused when several do).
std::optional<fs::path> video_of(const fs::path& dir, const std::string& file, const std::string& camera) {
  std::optional<fs::path> found;
  for (const char* ext : {".mp4", ".avi", ".mkv", ".mov", ".MP4", ".AVI", ".MKV", ".MOV"}) {
    const fs::path candidate = dir / (file + ext);
    std::error_code error;
    if (!fs::is_regular_file(candidate, error)) continue;
    if (found)
      throw InputError(candidate.string(), "camera " + camera + " has two videos: " + found->filename().string() +
                                               " and " + candidate.filename().string());
    found = candidate;
  }
  return found;
}

}  // namespace

std::map<std::string, long> parse_frame_offsets(const std::string& text, const std::string& option) {
  std::map<std::string, long> offsets;
  for (auto& [key, value] : parse_pairs(text, option)) {
    long number = 0;
    char tail = 0;
    if (std::sscanf(value.c_str(), "%ld%c", &number, &tail) != 1 || number < 0)
      throw OptionError(option + ": the offset of " + key + " (\"" + value + "\") is not a whole number >= 0");
    offsets[key] = number;
  }
  return offsets;
}

std::string CameraFootage::frame_name(long k) const {
  if (!numbered) return png_files.at(static_cast<std::size_t>(k + offset));
  char name[32];
  std::snprintf(name, sizeof name, "%06ld.png", k);
  return name;
}

std::vector<CameraFootage> find_footage(const std::string& dir, const std::vector<std::string>& cameras,
                                        const FootageOptions& options) {
  std::error_code error;
  if (!fs::is_directory(dir, error))
    throw InputError(dir, "not a directory (expected <camera>/<frame>.png or <camera>.mp4/.avi)");
  if (options.frames < 0) throw OptionError("frames must be >= 0");
  const fs::path root(dir);

  // (camera, file) pairs to look for.
  std::vector<std::pair<std::string, std::string>> wanted;
  if (!cameras.empty()) {
    for (const std::string& c : cameras) {
      const auto it = options.camera_map.find(c);
      wanted.emplace_back(c, it == options.camera_map.end() ? c : it->second);
    }
    for (const auto& [camera, file] : options.camera_map)
      if (std::find(cameras.begin(), cameras.end(), camera) == cameras.end())
        throw OptionError("--camera-map: \"" + camera + "\" is not a camera of the calibration");
  } else {
    std::map<std::string, std::string> camera_of_file;
    for (const auto& [camera, file] : options.camera_map) camera_of_file[file] = camera;
    std::set<std::string> files;
    for (const auto& entry : fs::directory_iterator(root)) {
      if (entry.is_directory() && !png_files(entry.path()).empty()) files.insert(entry.path().filename().string());
      if (entry.is_regular_file() && is_video_file(entry.path().string())) files.insert(entry.path().stem().string());
    }
    for (const std::string& file : files) {
      const auto it = camera_of_file.find(file);
      wanted.emplace_back(it == camera_of_file.end() ? file : it->second, file);
    }
    if (wanted.empty()) throw InputError(dir, "no camera footage (expected <camera>/<frame>.png or <camera>.mp4/.avi)");
  }
  for (const auto& entry : options.frame_offsets) {
    const std::string& key = entry.first;  // not a structured binding: clang 14 cannot capture one
    const bool known =
        std::any_of(wanted.begin(), wanted.end(), [&](const auto& w) { return w.first == key || w.second == key; });
    if (!known) throw OptionError("--frame-offset: \"" + key + "\" is not a camera of " + dir);
  }

  std::vector<CameraFootage> out;
  for (const auto& [camera, file] : wanted) {
    CameraFootage f;
    f.camera = camera;
    const fs::path folder = root / file;
    const std::optional<fs::path> video = video_of(root, file, camera);
    const bool has_folder = fs::is_directory(folder, error);
    if (video && has_folder)
      throw InputError(video->string(),
                       "camera " + camera + " has both a video and a frame folder (" + folder.string() + ")");
    if (video) {
      f.video = true;
      f.path = video->string();
      const VideoReader reader(f.path, camera);
      f.file_frames = reader.info().frames;
      f.width = reader.info().width;
      f.height = reader.info().height;
      f.fps = reader.info().fps;
    } else if (has_folder) {
      f.path = folder.string();
      f.png_files = png_files(folder);
      if (f.png_files.empty()) throw InputError(f.path, "no .png images for camera " + camera);
      f.file_frames = static_cast<long>(f.png_files.size());
      const Image first = read_png((folder / f.png_files.front()).string(), 3);
      f.width = first.width;
      f.height = first.height;
    } else {
      throw InputError((root / file).string(), "no footage for camera " + camera + " (expected the folder " + file +
                                                   "/ or " + file + ".mp4/.avi)");
    }
    if (auto it = options.frame_offsets.find(camera); it != options.frame_offsets.end()) f.offset = it->second;
    else if (auto it2 = options.frame_offsets.find(file); it2 != options.frame_offsets.end()) f.offset = it2->second;
    f.frames = f.file_frames - f.offset;
    if (f.frames <= 0)
      throw InputError(f.path, "camera " + camera + ": the frame offset " + std::to_string(f.offset) +
                                   " leaves no frame (it has " + std::to_string(f.file_frames) + ")");
    out.push_back(std::move(f));
  }

  const bool numbered =
      std::any_of(out.begin(), out.end(), [](const CameraFootage& f) { return f.video || f.offset > 0; });
  for (CameraFootage& f : out) f.numbered = numbered;
  auto described = [](const CameraFootage& f) {
    std::string s = std::to_string(f.frames) + " frames";
    if (f.offset) s += " after its offset of " + std::to_string(f.offset);
    return s;
  };
  if (options.frames > 0) {
    for (CameraFootage& f : out) {
      if (f.frames < options.frames)
        throw InputError(f.path, "camera " + f.camera + " has " + described(f) + ", fewer than the " +
                                     std::to_string(options.frames) + " asked for");
      f.frames = options.frames;
    }
  } else {
    const auto longest = std::max_element(out.begin(), out.end(), [](auto& a, auto& b) { return a.frames < b.frames; });
    for (const CameraFootage& f : out)
      if (f.frames < longest->frames)
        throw InputError(f.path, "camera " + f.camera + " has " + described(f) + " but camera " + longest->camera +
                                     " has " + described(*longest) +
                                     " (synchronise with --frame-offset, or use the first N frames with --count N)");
  }
  return out;
}

struct FootageReader::State {
  CameraFootage footage;
  int channels = 3;
  std::optional<VideoReader> video;
  long next = 0;  // the next frame index (after the offset) the video reader gives
};

FootageReader::FootageReader(const CameraFootage& footage, int channels) : state_(std::make_unique<State>()) {
  state_->footage = footage;
  state_->channels = channels;
  if (footage.video) {
    state_->video.emplace(footage.path, footage.camera);
    if (!state_->video->skip(footage.offset))
      throw InputError(footage.path, "camera " + footage.camera + ": the video ends before its offset");
  }
}

FootageReader::~FootageReader() = default;
FootageReader::FootageReader(FootageReader&&) noexcept = default;

Image FootageReader::read(long k) {
  State& s = *state_;
  const CameraFootage& f = s.footage;
  if (k < 0 || k >= f.frames)
    throw InputError(f.path, "camera " + f.camera + ": no frame " + std::to_string(k) + " (it has " +
                                 std::to_string(f.frames) + ")");
  if (!f.video)
    return read_png((fs::path(f.path) / f.png_files[static_cast<std::size_t>(k + f.offset)]).string(), s.channels);
  if (k < s.next)
    throw InputError(f.path, "camera " + f.camera + ": frame " + std::to_string(k) + " read after frame " +
                                 std::to_string(s.next - 1) + " (video frames are read in order)");
  Image rgb;
  if (!s.video->skip(k - s.next) || !s.video->read(rgb))
    throw InputError(f.path, "camera " + f.camera + ": the video ends at frame " +
                                 std::to_string(s.video->position() - f.offset) + ", before frame " +
                                 std::to_string(k));
  s.next = k + 1;
  if (rgb.width != f.width || rgb.height != f.height)
    throw InputError(f.path, "camera " + f.camera + ": frame " + std::to_string(k) + " is " +
                                 std::to_string(rgb.width) + "x" + std::to_string(rgb.height) + ", the first frame " +
                                 std::to_string(f.width) + "x" + std::to_string(f.height));
  if (s.channels == 3) return rgb;
  Image grey(rgb.width, rgb.height, 1);
  grey.source = rgb.source;
  for (std::size_t i = 0; i < grey.size(); ++i)
    grey.pixels[i] = static_cast<std::uint8_t>(
        (299 * rgb.pixels[3 * i] + 587 * rgb.pixels[3 * i + 1] + 114 * rgb.pixels[3 * i + 2] + 500) / 1000);
  return grey;
}

double footage_frame_rate(const std::vector<CameraFootage>& footage) {
  const CameraFootage* first = nullptr;
  for (const CameraFootage& f : footage) {
    if (!f.video || !(f.fps > 0)) continue;
    if (!first) {
      first = &f;
    } else if (std::abs(f.fps - first->fps) > 1e-3 * first->fps) {
      char rates[128];
      std::snprintf(rates, sizeof rates, "%.6g fps, but camera %s (%s) has %.6g fps", f.fps, first->camera.c_str(),
                    first->path.c_str(), first->fps);
      throw InputError(f.path, "camera " + f.camera + " runs at " + rates +
                                   ": the videos must share one frame rate (re-encode one, or give --fps)");
    }
  }
  return first ? first->fps : 0.0;
}

}  // namespace kcgmm
