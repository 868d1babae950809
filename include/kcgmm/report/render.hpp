// Pictures of a fitted model over its voxels, like the paper's fig. 9–10: a
// small software renderer (no GPU, no display), written as PNG.
//
// Orthographic projection from a viewpoint given by azimuth and elevation
// about the world's up axis. With up = z (the body model's frame: facing −y,
// its right at −x):
//   front  azimuth 0,   elevation 0: the camera on −y, looking along +y;
//                                    world +x to the right of the image;
//   side   azimuth 90:  the camera on +x (the body's left), looking along −x;
//   back   azimuth 180; top: elevation 90, the camera above, the front of the
//   body at the bottom of the image.
// Azimuth turns the camera counter-clockwise seen from above (from −y toward
// +x); elevation lifts it toward the up axis. For up = y the front camera is on
// +z (the hand model's palmar side); for up = x it is on +z.
//
// What is drawn, back to front:
//   - voxels: z-buffered cubes of the frame's voxel size, flat-shaded per face
//     (grey; points of a cloud without a voxel size as small cubes);
//   - the fitted Gaussians: each component N(μ_i, R_i Λ_i R_iᵀ) as the
//     ellipsoid μ_i + R_i diag(k·√Λ_i) S² at k = `sigma` (1σ or 2σ; for a
//     uniform solid 2σ is about its extent), z-buffered among themselves,
//     Gouraud-shaded in the segment's colour, composited over the voxels
//     (mostly opaque in front of them, faint where voxels are in front);
//   - the truth skeleton (green) when given, then the estimated skeleton
//     (dark): lines between joints and sites through each segment, as in the
//     report's viewer, drawn on top.
// The view is fitted to what is drawn with a margin; supersampled for
// anti-aliasing.
#pragma once

#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/points.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/progress.hpp>
#include <kcgmm/core/track.hpp>

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

struct View {
  double azimuth_deg = 0;
  double elevation_deg = 0;
};

// "front", "back", "side" (= "left"), "right", "top", "bottom", or
// "AZIMUTH,ELEVATION" in degrees (elevation in [−90, 90]). Throws OptionError.
View parse_view(const std::string& text);

struct RenderOptions {
  int width = 640;
  int height = 800;
  View view;
  std::string up = "z";  // x, y, z, -x, -y, -z
  double sigma = 2.0;    // ellipsoid size in standard deviations (1 or 2)
  bool voxels = true, ellipsoids = true, skeleton = true, truth = true;
  int supersample = 2;   // 1–4
  double margin = 0.06;  // fraction of the image left around what is drawn
  // Empty when valid, else the reason (names the field).
  std::string validate() const;
};

// What one picture shows. `joints`: the estimated joints and sites by name
// (a record's "joints"); `truth_joints` and `voxels` are optional.
struct RenderScene {
  const Model* model = nullptr;
  const Pose* pose = nullptr;
  const std::map<std::string, Vec3>* joints = nullptr;
  const std::map<std::string, Vec3>* truth_joints = nullptr;
  const PointSet* voxels = nullptr;
};

// An RGB image of the scene. Throws OptionError for invalid options.
Image render_scene(const RenderScene& scene, const RenderOptions& options);

// The colour of segment i (RGB, 0–255), shared with the report's viewer.
std::array<std::uint8_t, 3> segment_color(int segment);

// Which records to render: the one with frame number `frame`, or every
// `every`-th record in frame order (starting with the first); all when neither.
struct RenderSelection {
  std::optional<long> frame;
  long every = 0;
};

struct RenderedFrame {
  long frame = 0;
  std::string path;
  std::size_t voxels = 0;  // drawn (0 without frames)
};

// Renders the selected records to `out_dir`/frame_NNNNNN.png (the directory is
// created). `frames` (optional) gives the voxels, matched to records by
// match_frame_files (report.hpp); `truth` (optional) is matched by frame
// number; `poses_name` names the estimate in messages. Throws InputError for a
// frame number that is not in `estimate`, a record missing a segment, or a
// frame file that fails to load.
std::vector<RenderedFrame> render_poses(const Model& model, const std::vector<PoseRecord>& estimate,
                                        const std::string& poses_name, const std::vector<PoseRecord>* truth,
                                        const FrameSource* frames, const RenderSelection& selection,
                                        const RenderOptions& options, const std::string& out_dir,
                                        const ProgressCallback& progress = {});

}  // namespace kcgmm
