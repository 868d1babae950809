// `kcgmm synth body`: a clip retargeted onto a body, rendered into a camera ring.
#include "body_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>

#include <omp.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <regex>

namespace kcgmm {

namespace fs = std::filesystem;
using body_detail::ColoredMesh;

namespace {

constexpr int kMaxFrames = 1000000;  // six-digit frame names
constexpr double kGroundPercentile = 0.2;

std::string frame_png(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu.png", index);
  return buf;
}

void make_directory(const fs::path& dir) { io::make_directory(dir.string()); }

// Our own six-digit frames beyond `count`, and camera folders C<n> of an earlier
// run with more cameras (`kcgmm silhouettes` takes every sub-folder for a camera).
void remove_stale(const fs::path& dir, std::size_t count, const std::vector<Camera>& cameras, bool folders) {
  static const std::regex frame(R"(^(\d{6})\.png$)");
  static const std::regex camera_folder(R"(^C\d+$)");
  static const std::regex camera_png(R"(^C\d+\.png$)");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  auto ours = [&](const std::string& name) {
    for (const Camera& c : cameras)
      if (name == c.name || name == c.name + ".png") return true;
    return false;
  };
  auto remove = [](const fs::path& p, bool all) {
    std::error_code rm;
    if (all) fs::remove_all(p, rm);
    else fs::remove(p, rm);
    if (rm) throw InputError(p.string(), "cannot remove a file of an earlier run: " + rm.message());
  };
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (folders && entry.is_directory()) {
      if (std::regex_match(name, camera_folder) && !ours(name)) {
        // Only a folder holding nothing but frame images.
        bool only_frames = true;
        for (const auto& inner : fs::directory_iterator(entry.path()))
          only_frames = only_frames && std::regex_match(inner.path().filename().string(), frame);
        if (only_frames) remove(entry.path(), true);
        continue;
      }
      if (ours(name))
        for (const auto& inner : fs::directory_iterator(entry.path())) {
          std::smatch m;
          const std::string f = inner.path().filename().string();
          if (std::regex_match(f, m, frame) && std::stoul(m[1].str()) >= count) remove(inner.path(), false);
        }
    } else if (!folders && std::regex_match(name, camera_png) && !ours(name)) {
      remove(entry.path(), false);
    }
  }
  if (ec) throw InputError(dir.string(), "cannot list: " + ec.message());
}

std::uint32_t mix(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

nlohmann::ordered_json vec_json(const Vec3& v) {
  // Micrometres are plenty; short lines.
  auto r = [](double x) { return std::round(x * 1e6) / 1e6; };
  return nlohmann::ordered_json::array({r(v.x()), r(v.y()), r(v.z())});
}

std::string joints_line(long frame, double time, const std::string& model, const std::string& source,
                        const std::map<std::string, Vec3>& joints, const Model* segments_model, const Pose* pose) {
  nlohmann::ordered_json j;
  j["schema"] = kPoseSchema;
  j["frame"] = frame;
  j["time"] = time;
  if (!model.empty()) j["model"] = model;
  if (!source.empty()) j["source"] = source;
  nlohmann::ordered_json js = nlohmann::ordered_json::object();
  for (const std::string& name : body_detail::humaneva_names()) js[name] = vec_json(joints.at(name));
  j["joints"] = std::move(js);
  if (segments_model && pose) {
    nlohmann::ordered_json segs = nlohmann::ordered_json::object();
    for (int s = 0; s < segments_model->num_segments(); ++s) {
      const ComponentState& c = pose->components[s];
      nlohmann::ordered_json rot = nlohmann::ordered_json::array();
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) rot.push_back(std::round(c.R(r, k) * 1e9) / 1e9);
      segs[segments_model->segments[s].name] = {{"center", vec_json(c.mu)}, {"rotation", rot}};
    }
    j["segments"] = std::move(segs);
  }
  return j.dump();
}

void write_text(const fs::path& path, const std::string& text) { io::write_atomically(path.string(), text); }

// The body of one frame: triangles, truth joints and (model mode) the pose.
struct Frame {
  std::vector<Vec3> vertices;
  std::map<std::string, Vec3> joints;
  Pose pose;
};

class BodySource {
 public:
  virtual ~BodySource() = default;
  virtual Frame frame(std::size_t clip_frame) const = 0;
  virtual const std::vector<Triangle>& triangles() const = 0;
  virtual std::vector<Vec3> base_colors(const Frame& frame) const = 0;
  virtual std::string model_name() const = 0;
  virtual const Model* model() const { return nullptr; }
  virtual double scale() const = 0;
  virtual bool rest_calibrated() const { return false; }
};

class MeshSource : public BodySource {
 public:
  MeshSource(const BvhClip& clip, const BodySynthOptions& options)
      : body_(load_makehuman(options.makehuman)), retarget_(body_, clip, options.retarget) {
    const std::vector<Vec3> bone_colors = body_detail::makehuman_bone_colors(body_);
    const std::vector<int> dominant = body_.dominant_bones();
    for (int b : dominant) colors_.push_back(bone_colors[b]);
  }
  Frame frame(std::size_t clip_frame) const override {
    const SkeletonPose pose = retarget_.pose(clip_frame);
    Frame f;
    f.vertices = skin(body_, pose);
    f.joints = makehuman_humaneva_joints(body_, pose);
    return f;
  }
  const std::vector<Triangle>& triangles() const override { return body_.triangles; }
  std::vector<Vec3> base_colors(const Frame&) const override { return colors_; }
  std::string model_name() const override { return "makehuman"; }
  double scale() const override { return retarget_.scale(); }
  bool rest_calibrated() const override { return retarget_.rest_calibrated(); }

 private:
  MakeHumanBody body_;
  BvhRetargeter retarget_;
  std::vector<Vec3> colors_;
};

class ModelSource : public BodySource {
 public:
  ModelSource(const BvhClip& clip, const BodySynthOptions& options)
      : clip_(&clip), model_(resolve_model(options.model)) {
    fk_.scale = options.retarget.clip_scale > 0 ? options.retarget.clip_scale : guess_scale(clip);
    auto leg = [](const std::map<std::string, Vec3>& j) {
      return 0.5 *
             ((j.at("left_knee") - j.at("left_hip")).norm() + (j.at("left_ankle") - j.at("left_knee")).norm() +
              (j.at("right_knee") - j.at("right_hip")).norm() + (j.at("right_ankle") - j.at("right_knee")).norm());
    };
    const auto model_points = named_points(model_, rest_pose(model_));
    for (const std::string& name : body_detail::humaneva_names())
      if (!model_points.count(name))
        throw InputError(options.model, "model '" + model_.name + "' has no joint or site '" + name + "'");
    const double clip_leg = leg(humaneva_joints(clip, forward_kinematics(clip, 0, fk_)));
    if (!(clip_leg > 0)) throw InputError(clip.file, "the clip's legs have no length");
    scale_ = leg(model_points) / clip_leg;
    // Fine enough that the polygons stay within 0.5 mm of the solids.
    const Frame rest = frame(0);
    mesh_ = body_detail::tessellate_model(model_, rest.pose);
  }
  Frame frame(std::size_t clip_frame) const override {
    std::map<std::string, Vec3> joints = humaneva_joints(*clip_, forward_kinematics(*clip_, clip_frame, fk_));
    joints["pelvis"] = 0.5 * (joints.at("left_hip") + joints.at("right_hip"));  // the model's pelvis site
    for (auto& [name, p] : joints) p *= scale_;
    Frame f;
    f.pose = pose_model_from_joints(model_, joints);
    const ColoredMesh mesh = body_detail::tessellate_model(model_, f.pose);
    f.vertices = mesh.vertices;
    const auto points = named_points(model_, f.pose);
    for (const std::string& name : body_detail::humaneva_names()) f.joints[name] = points.at(name);
    return f;
  }
  const std::vector<Triangle>& triangles() const override { return mesh_.triangles; }
  std::vector<Vec3> base_colors(const Frame&) const override { return mesh_.colors; }
  std::string model_name() const override { return model_.name; }
  const Model* model() const override { return &model_; }
  double scale() const override { return scale_; }

 private:
  const BvhClip* clip_;
  Model model_;
  BvhFkOptions fk_;
  double scale_ = 1;
  ColoredMesh mesh_;
};

void shift(Frame& f, double dz) {
  const Vec3 d(0, 0, dz);
  for (Vec3& v : f.vertices) v += d;
  for (auto& [name, p] : f.joints) p += d;
  for (ComponentState& c : f.pose.components) c.mu += d;
}

}  // namespace

std::string BodySynthOptions::validate() const {
  if (motion.empty()) return "synth body: --motion (a BVH file) is required";
  if (first < 0) return "synth body: first must be >= 0, got " + std::to_string(first);
  if (every < 0) return "synth body: every must be >= 0 (0: automatic), got " + std::to_string(every);
  if (frames < 0 || frames >= kMaxFrames)
    return "synth body: frames must be in [0, " + std::to_string(kMaxFrames) + "), got " + std::to_string(frames);
  if (threads < 0) return "synth body: threads must be >= 0";
  if (body == SynthBodyKind::mesh && makehuman.empty()) return "synth body: the MakeHuman directory is empty";
  for (const std::string& why : {retarget.validate(), rig.validate(), scene.validate()})
    if (!why.empty()) return why;
  return {};
}

BodySynthReport synthesize_body(const std::string& directory, const BodySynthOptions& options,
                                const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  throw_if_invalid(options.validate());
  BodySynthReport report;
  report.directory = directory;
  report.motion = options.motion;
  report.body = options.body == SynthBodyKind::mesh ? "mesh" : "model";

  const BvhClip clip = read_bvh(options.motion);
  report.clip_frames = clip.num_frames();
  report.naming = humaneva_naming(clip);
  if (!(clip.frame_time > 0)) throw InputError(clip.file, "frame time must be positive");
  if (static_cast<std::size_t>(options.first) >= clip.num_frames())
    throw OptionError("synth body: first frame " + std::to_string(options.first) + " is beyond the clip's " +
                      std::to_string(clip.num_frames()) + " frames");
  report.clip_rate = 1.0 / clip.frame_time;
  report.every =
      options.every > 0 ? options.every : std::max(1, static_cast<int>(std::lround(report.clip_rate / 60.0)));
  report.first = options.first;
  report.output_rate = report.clip_rate / report.every;
  std::vector<std::size_t> clip_frames;
  for (std::size_t f = options.first; f < clip.num_frames(); f += report.every) {
    if (options.frames > 0 && clip_frames.size() >= static_cast<std::size_t>(options.frames)) break;
    if (clip_frames.size() >= static_cast<std::size_t>(kMaxFrames)) break;
    clip_frames.push_back(f);
  }
  const std::size_t M = clip_frames.size();

  std::unique_ptr<BodySource> source;
  if (options.body == SynthBodyKind::mesh) source = std::make_unique<MeshSource>(clip, options);
  else source = std::make_unique<ModelSource>(clip, options);
  report.scale = source->scale();
  report.rest_calibrated = source->rest_calibrated();

  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();

  // Pass 1: the lowest point of every frame (ground) and the region covered.
  std::vector<double> lowest(M);
  std::vector<Bounds> boxes(M);
  std::exception_ptr error;
  std::mutex lock;
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (long k = 0; k < static_cast<long>(M); ++k) {
    try {
      const Frame f = source->frame(clip_frames[k]);
      Bounds b{Vec3::Constant(std::numeric_limits<double>::infinity()),
               Vec3::Constant(-std::numeric_limits<double>::infinity())};
      for (const Vec3& v : f.vertices) {
        b.min = b.min.cwiseMin(v);
        b.max = b.max.cwiseMax(v);
      }
      lowest[k] = b.min.z();
      boxes[k] = b;
    } catch (...) {
      std::lock_guard<std::mutex> g(lock);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  {
    std::vector<double> sorted = lowest;
    std::sort(sorted.begin(), sorted.end());
    report.ground_shift = -sorted[static_cast<std::size_t>(kGroundPercentile * (M - 1))];
    report.lowest_range = {sorted.front() + report.ground_shift, sorted.back() + report.ground_shift};
  }
  Bounds subject = boxes.front();
  for (const Bounds& b : boxes) {
    subject.min = subject.min.cwiseMin(b.min);
    subject.max = subject.max.cwiseMax(b.max);
  }
  subject.min.z() += report.ground_shift;
  subject.max.z() += report.ground_shift;
  report.subject = subject;

  // The rig and the room.
  report.cameras = make_rig(subject, options.rig);
  SceneOptions scene = options.scene;
  {
    Bounds room = subject;
    for (const Camera& c : report.cameras) {
      room.min = room.min.cwiseMin(c.center());
      room.max = room.max.cwiseMax(c.center());
    }
    room.min -= Vec3(2, 2, 0);
    room.max += Vec3(2, 2, 0);
    room.min.z() = 0;
    room.max.z() = std::max(room.max.z() + 1.5, 3.5);
    scene.room = room;
  }
  const std::size_t C = report.cameras.size();

  const fs::path out(directory);
  make_directory(out);
  for (const Camera& c : report.cameras) {
    make_directory(out / "silhouettes" / c.name);
    if (options.images) make_directory(out / "images" / c.name);
  }
  if (options.images) make_directory(out / "background");
  write_cameras((out / "cameras.json").string(), report.cameras);

  std::vector<CameraRenderer> renderers;
  for (const Camera& c : report.cameras) renderers.emplace_back(c);
  std::vector<Image> backgrounds(C), floors(C);
  if (options.images) {
#pragma omp parallel for num_threads(threads)
    for (long c = 0; c < static_cast<long>(C); ++c) backgrounds[c] = render_background(renderers[c], scene, &floors[c]);
    for (std::size_t c = 0; c < C; ++c)
      write_png((out / "background" / (report.cameras[c].name + ".png")).string(), backgrounds[c]);
  }

  // Pass 2: render and write every frame.
  std::vector<std::string> lines(M);
  std::vector<double> fraction(M, 0);
  std::vector<int> border(M, 0), empty(M, 0);
  std::size_t done = 0;
  const Vec3 light = scene.light.normalized();
  const std::vector<Triangle>& triangles = source->triangles();
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (long k = 0; k < static_cast<long>(M); ++k) {
    try {
      Frame f = source->frame(clip_frames[k]);
      shift(f, report.ground_shift);
      std::vector<Vec3> colors, shadow;
      if (options.images) {
        colors = body_detail::shade_vertices(body_detail::vertex_normals(f.vertices, triangles), source->base_colors(f),
                                             scene);
        shadow.reserve(f.vertices.size());
        for (const Vec3& v : f.vertices) shadow.push_back(v - (v.z() / light.z()) * light);
      }
      for (std::size_t c = 0; c < C; ++c) {
        const CameraRenderer& r = renderers[c];
        const Image mask = r.silhouette(f.vertices, triangles);
        std::size_t count = 0;
        bool touches = false;
        for (int row = 0; row < mask.height; ++row)
          for (int col = 0; col < mask.width; ++col)
            if (mask.at(col, row)) {
              ++count;
              touches = touches || row == 0 || col == 0 || row == mask.height - 1 || col == mask.width - 1;
            }
        fraction[k] += double(count) / mask.size() / C;
        border[k] |= touches;
        empty[k] += count == 0;
        write_png((out / "silhouettes" / report.cameras[c].name / frame_png(k)).string(), mask, /*fast=*/true);
        if (!options.images) continue;
        Image image = backgrounds[c];
        Image shade_mask(mask.width, mask.height, 1, 0);
        r.cover(shadow, triangles, shade_mask, 255);
        for (std::size_t i = 0; i < shade_mask.size(); ++i)
          if (shade_mask.pixels[i] && floors[c].pixels[i])
            for (int ch = 0; ch < 3; ++ch)
              image.pixels[3 * i + ch] =
                  static_cast<std::uint8_t>(std::lround(image.pixels[3 * i + ch] * scene.shadow_factor));
        Image drawn(mask.width, mask.height, 1, 0);
        r.shade(f.vertices, triangles, colors, image, drawn);
        if (scene.image_noise > 0) {
          const std::uint32_t seed =
              mix(static_cast<std::uint32_t>(k) * 2654435761U ^ mix(static_cast<std::uint32_t>(c) + 1));
          for (std::size_t i = 0; i < image.pixels.size(); ++i) {
            const double u = mix(seed ^ static_cast<std::uint32_t>(i) * 0x9e3779b9U) / 4294967295.0;
            const long v = std::lround(image.pixels[i] + (2 * u - 1) * scene.image_noise);
            image.pixels[i] = static_cast<std::uint8_t>(std::clamp(v, 0L, 255L));
          }
        }
        write_png((out / "images" / report.cameras[c].name / frame_png(k)).string(), image, /*fast=*/true);
      }
      const std::string src = fs::path(clip.file).filename().string() + "#" + std::to_string(clip_frames[k]);
      // The clip's own time from the first output frame, at its rate.
      const double time = static_cast<double>(clip_frames[k] - clip_frames[0]) / clip.frame_rate();
      lines[k] = joints_line(k, time, source->model_name(), src, f.joints, source->model(),
                             source->model() ? &f.pose : nullptr);
      if (k == 0) {
        nlohmann::ordered_json init;
        init["schema"] = kPoseSchema;
        init["frame"] = 0;
        nlohmann::ordered_json js = nlohmann::ordered_json::object();
        for (const std::string& name : body_detail::humaneva_names()) js[name] = vec_json(f.joints.at(name));
        init["joints"] = std::move(js);
        write_text(out / "init.json", init.dump(1) + "\n");
      }
      std::lock_guard<std::mutex> g(lock);
      ++done;
      if (progress) progress(done, M);
    } catch (...) {
      std::lock_guard<std::mutex> g(lock);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);

  std::string truth;
  for (const std::string& l : lines) truth += l + "\n";
  write_text(out / "truth.jsonl", truth);
  remove_stale(out / "silhouettes", M, report.cameras, true);
  if (options.images) {
    remove_stale(out / "images", M, report.cameras, true);
    remove_stale(out / "background", M, report.cameras, false);
  }

  report.frames = M;
  for (std::size_t k = 0; k < M; ++k) {
    report.mean_subject_fraction += fraction[k] / M;
    report.border_frames += border[k];
    report.empty_silhouettes += empty[k];
  }
  if (report.border_frames)
    report.warnings.push_back(std::to_string(report.border_frames) +
                              " frames have a silhouette touching the image border");
  if (report.empty_silhouettes)
    report.warnings.push_back(std::to_string(report.empty_silhouettes) + " silhouettes are empty");
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace kcgmm
