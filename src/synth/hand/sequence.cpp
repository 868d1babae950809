// Writing a synthetic sequence: binvox frames, truth poses and the start pose.
#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/synth/hand.hpp>
#include "io/file_util.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>

namespace kcgmm {

namespace fs = std::filesystem;

namespace {

// Shortest readable form of a length for messages ("0.005", "1e-06").
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

constexpr int kMaxFrames = 100000;  // six-digit names; motion and poses held in memory stay ~100 MB

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

std::string frame_name(long index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06ld.binvox", index);
  return buf;
}

void make_directory(const fs::path& dir) { io::make_directory(dir.string()); }

// Frames left by an earlier, longer run would be read as part of this sequence:
// remove our own six-digit frame files beyond the new count (nothing else).
void remove_stale_frames(const fs::path& frames_dir, std::size_t count) {
  static const std::regex ours(R"(^(\d{6})\.binvox$)");
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(frames_dir, ec)) {
    const std::string name = entry.path().filename().string();
    std::smatch m;
    if (!std::regex_match(name, m, ours) || std::stoul(m[1].str()) < count) continue;
    std::error_code rm;
    fs::remove(entry.path(), rm);
    if (rm) throw InputError(entry.path().string(), "cannot remove a frame of an earlier run: " + rm.message());
  }
  if (ec) throw InputError(frames_dir.string(), "cannot list: " + ec.message());
}

}  // namespace

std::string SynthOptions::validate() const {
  if (frames < 0) return "frames must be >= 0 (0: the motion's default), got " + std::to_string(frames);
  if (frames >= kMaxFrames) return "frames must be below " + std::to_string(kMaxFrames);
  if (!std::isfinite(voxel_size) || !(voxel_size > 0))
    return "voxel size must be finite and positive (metres), got " + number(voxel_size);
  if (motion.empty()) return "motion is empty: use wave, random or a .bvh file";
  if (model.empty()) return "model is empty: a built-in name (hand) or a model file";
  if (max_voxels == 0) return "max_voxels must be positive";
  return {};
}

bool SynthOptions::motion_is_bvh() const {
  if (motion == "wave" || motion == "random") return false;
  const std::string m = lower(motion);
  if (m.size() > 4 && m.compare(m.size() - 4, 4, ".bvh") == 0) return true;
  std::error_code ec;
  return fs::is_regular_file(motion, ec);
}

std::vector<JointAngles> make_motion(const Model& model, const SynthOptions& options) {
  throw_if_invalid(options.validate());
  if (options.motion == "wave") return wave_motion(model, options.frames ? options.frames : 430);
  if (options.motion == "random") return random_motion(model, options.frames ? options.frames : 430, options.seed);
  if (options.motion_is_bvh()) return bvh_hand_motion(model, options.motion, options.frames);
  throw OptionError("unknown motion '" + options.motion + "': use wave, random or the path of a .bvh file");
}

SynthReport write_sequence(const std::string& directory, const Model& model, const std::vector<JointAngles>& motion,
                           double voxel_size, const SynthProgress& progress, std::size_t max_voxels,
                           double frame_rate) {
  const auto start = std::chrono::steady_clock::now();
  if (motion.empty()) throw OptionError("the motion has no frames");
  if (motion.size() >= std::size_t(kMaxFrames))
    throw OptionError("at most " + std::to_string(kMaxFrames - 1) + " frames, got " + std::to_string(motion.size()));
  if (!std::isfinite(voxel_size) || !(voxel_size > 0))
    throw OptionError("voxel size must be finite and positive (metres), got " + number(voxel_size));
  for (std::size_t f = 0; f < motion.size(); ++f)
    if (motion[f].angles.size() != model.joints.size())
      throw OptionError("frame " + std::to_string(f) + " of the motion has angles for " +
                        std::to_string(motion[f].angles.size()) + " joints, model '" + model.name + "' has " +
                        std::to_string(model.joints.size()));

  // Every frame's grid size first, so a too-fine voxel fails before any file.
  for (const JointAngles& q : motion) voxel_grid_bounds(model, forward_kinematics(model, q), voxel_size, max_voxels);
  // And a too-coarse one: fewer voxels than segments is no image of the body.
  {
    const VoxelGrid first = voxelize(model, forward_kinematics(model, motion.front()), voxel_size, max_voxels);
    const auto occupied = std::size_t(std::count(first.occupied.begin(), first.occupied.end(), std::uint8_t(1)));
    if (occupied < model.segments.size() * 8)
      throw OptionError("voxel size " + number(voxel_size) + " m is too coarse for model '" + model.name +
                        "': frame 0 has " + std::to_string(occupied) + " voxels for " +
                        std::to_string(model.segments.size()) + " segments (at least 8 per segment)");
  }

  const fs::path dir(directory);
  const fs::path frames_dir = dir / "frames";
  make_directory(frames_dir);
  remove_stale_frames(frames_dir, motion.size());

  SynthReport report;
  report.directory = directory;
  report.model = model.name;
  report.voxel_size = voxel_size;
  PoseWriter truth((dir / "truth.jsonl").string());
  double occupied_sum = 0;
  for (std::size_t f = 0; f < motion.size(); ++f) {
    const Pose pose = forward_kinematics(model, motion[f]);
    const VoxelGrid grid = voxelize(model, pose, voxel_size, max_voxels);
    SynthFrame frame;
    frame.index = long(f);
    frame.path = (frames_dir / frame_name(long(f))).string();
    frame.dims = grid.dims;
    frame.occupied = std::size_t(std::count(grid.occupied.begin(), grid.occupied.end(), std::uint8_t(1)));
    write_binvox(frame.path, grid);
    PoseRecord record = make_record(model, pose, long(f));
    if (frame_rate > 0) record.time = static_cast<double>(f) / frame_rate;
    truth.write(record);
    if (f == 0) write_pose_file((dir / "init.json").string(), record);
    occupied_sum += double(frame.occupied);
    report.frames.push_back(frame);
    if (progress) progress(report.frames.back(), f + 1, motion.size());
  }
  const auto counts = [&] {
    std::vector<std::size_t> c;
    for (const auto& fr : report.frames) c.push_back(fr.occupied);
    return c;
  }();
  report.min_occupied = *std::min_element(counts.begin(), counts.end());
  report.max_occupied = *std::max_element(counts.begin(), counts.end());
  report.mean_occupied = occupied_sum / double(counts.size());
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

SynthReport synthesize(const std::string& directory, const SynthOptions& options, const SynthProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  throw_if_invalid(options.validate());
  const Model model = resolve_model(options.model);
  const std::vector<JointAngles> motion = make_motion(model, options);
  const double rate = options.motion_is_bvh() ? read_bvh(options.motion).frame_rate() : 0.0;
  SynthReport report = write_sequence(directory, model, motion, options.voxel_size, progress, options.max_voxels, rate);
  report.motion = options.motion;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();  // with the motion
  return report;
}

}  // namespace kcgmm
