// Synthetic multi-camera captures of a human body: the `kcgmm synth body` rig.
//
// A mocap clip (BVH) drives a body; the body is rendered into a ring of
// calibrated cameras as silhouettes and colour images, with the true joints
// written beside them, in the layout `kcgmm silhouettes`, `carve`, `track` and
// `eval` read:
//   DIR/cameras.json                    camera.hpp's format (x_cam = R·x_world + t, metres, Z up)
//   DIR/images/<camera>/000000.png      RGB frames over a textured room
//   DIR/background/<camera>.png         the empty room (no subject, no shadow)
//   DIR/silhouettes/<camera>/000000.png 8-bit masks, 255 = subject (the exact coverage)
//   DIR/truth.jsonl                     the 15 HumanEva joints per frame (kcgmm.pose/1, joints only)
//   DIR/init.json                       frame 0's joints only: a user with one annotated frame
// Frame numbers are output indices 0..M−1, the PNG names.
//
// Two bodies:
//   mesh  (default) The MakeHuman neutral adult (data/mesh/makehuman:
//         base.obj's group `body`, default.mhskel, default_weights.mhw), its
//         skeleton posed from the clip (BvhRetargeter) and skinned by linear
//         blend skinning. Truth: the posed MakeHuman skeleton's joints, i.e. the
//         skeleton that cast the silhouettes, not the clip's.
//   model The project's body model (models/body.yaml), cylinders and an
//         ellipsoid, posed from the clip's HumanEva joints (pose_model_from_joints)
//         and tessellated finely; the clean reference case. Truth: the model's
//         joints and sites.
//
// MakeHuman in kcgmm's world: base.obj is in decimetres, Y up, facing +z, origin
// at the pelvis; it is loaded in metres with (x, y, z) → (x, −z, y) (bvh.hpp's
// Y-up → Z-up rotation), so the body faces −y with its left at +x, like
// models/body.yaml. Linear blend skinning: bone b has a world rotation G_b
// (relative to the rest pose) and a posed head p_b, and a vertex x with weights
// w_b (normalised to sum 1 per vertex) goes to
//     x' = Σ_b w_b (G_b (x − h_b) + p_b),   h_b: the bone's rest head.
// Forward kinematics is rigid: p_b = p_parent + G_parent (h_b − h_parent), so
// every bone keeps its length and its head stays where it sat on its parent.
//
// Retargeting (BvhRetargeter). The clip and MakeHuman are both described by
// anatomical points (hips, knees, ankles, toes, thorax, skull base, head top,
// shoulders, elbows, wrists, hand ends) and 16 segments (pelvis, chest, neck,
// head, upper/lower arms, hands, thighs, shins, feet). Each segment has an
// anatomical frame F built from a primary vector (its bone: distal − proximal
// point; the hip axis for the pelvis, the shoulder axis for the chest) and a
// secondary one (the trunk's forward direction, or up, or the hip axis for the
// feet), Gram–Schmidt. Segment s is carried in the clip by joint j (the parent
// of its distal point), whose world rotation is R_j(t), so F_s(t) = R_j(t) L_s
// with a constant L_s, the anatomical frame in j's local axes. L_s is calibrated
// once:
//   rest:    from the clip's rest FK when it is a standing pose (CMU files: their
//            rest is a T-pose or arms-down pose facing +z of the file);
//   average: otherwise (Bandai files, whose rest lays every bone along local X),
//            the SO(3) mean of R_j(t)ᵀ F_s(t) over the clip's frames, weighted by
//            how well the secondary vector is defined, i.e. the clip's average
//            twist of each segment about its bone relative to the trunk.
// Segments whose distal point coincides with the proximal one (Bandai's hands
// and head: zero-length end sites) take their parent segment's frame for the
// calibration. The MakeHuman segment s gets the world rotation
//     G_s(t) = R_j(t) L_s F_s^MHᵀ,
// which sends MakeHuman's rest bone direction exactly onto the clip's current
// bone direction and its secondary axis onto the clip's. MakeHuman bones map to
// segments: root, pelvis.L/R, spine05 → pelvis; spine04, spine03 → 1/3 and 2/3
// of the way from pelvis to chest (slerp); spine02, spine01 → chest; neck01–03 →
// neck; head → head; upperarm01/02 → upper arm; lowerarm01/02 → lower arm;
// wrist → hand; upperleg01/02 → thigh; lowerleg01/02 → shin; foot → foot; every
// other bone (clavicles, fingers, toes, face, breasts) keeps its parent's
// rotation, so the clip's collar joints are not followed (MakeHuman's shoulders
// ride with the chest). The first bone of each limb pair (upperarm01,
// lowerarm01, upperleg01, lowerleg01) then gives back half of the limb's twist
// about its own axis relative to its parent (swing-twist split; the bone's
// direction and tail do not move), so skinning spreads a forearm's or thigh's
// twist over two bones instead of pinching the joint. The pelvis point (midpoint of the hips) goes to s · (the clip's
// hip midpoint), s = MakeHuman leg length (hip–knee–ankle) / the clip's, so the trajectory is scaled to MakeHuman's
// proportions; synthesize_body then lifts the body by one constant so that its lowest skin point in a typical frame
// (the 20th percentile over the frames) touches z = 0.
//
// The truth joints of MakeHuman (makehuman_humaneva_joints): pelvis = midpoint
// of the hip joints (models/body.yaml's pelvis site), thorax = neck01's head
// (base of the neck), head = the head bone's tail (top of the skull, 1 cm under
// the skin), shoulders = upperarm01 heads, elbows = lowerarm01 heads, wrists =
// wrist heads, hips = upperleg01 heads, knees = lowerleg01 heads, ankles = foot
// heads (these coincide with base.obj's joint-* cubes). Relation to the clip:
// the pelvis is at s × the clip's hip midpoint, the hip axis and every limb
// segment (shoulder→elbow, elbow→wrist, hip→knee, knee→ankle) point exactly
// along the clip's, the shoulder axis within the clip's collar motion (< 3°);
// lengths are MakeHuman's. So joint positions differ from s × the clip's by the
// two skeletons' proportions: on the Bandai walk by up to 6 cm at hips, knees
// and ankles and 13 cm at the thorax, shoulders, elbows and wrists (Bandai's
// hips and shoulders are narrower and its trunk shorter; body_synth_test). The
// clip's own "head" differs by definition (Bandai's is the skull base).
//
// Rendering. Every triangle is rasterised against the pixel centres (camera.hpp's
// convention: pixel (c, r) is covered when its centre's viewing ray passes
// through the triangle). Pixel centres are undistorted once per camera into
// normalised coordinates, where a triangle in front of the camera projects with
// straight edges, so the coverage is exact with distortion too. The colour image
// z-buffers the same triangles (depth from the ray/plane intersection), shades
// each vertex (Lambert, one key light plus ambient) with a per-region colour
// (shirt, trousers, skin, shoes), and lays it over the room: a floor of 0.5 m
// tiles, striped walls and a ceiling (procedural, deterministic), with the
// subject's shadow, the mesh flattened onto z = 0 along the key light, darkening
// the floor by `shadow_factor` at unchanged hue and saturation, so that the HSI
// shadow test of silhouette.hpp classifies it as shadow. Optional sensor noise
// of `image_noise` grey levels (uniform, deterministic) is added to the frames,
// not to the backgrounds (default 0: noise makes the PNG frames ~2.5× larger).
// Frames are written with libpng's fast setting (larger files, several times
// faster than write_png's default deflate).
//
// The rig (make_rig), HumanEva-II-like: N cameras (default 4) evenly around the
// subject's region, 656×490 pixels, no distortion unless asked. The region is
// the box of every skin point over the whole clip; the cameras stand on the
// circle through the corners of the square around that box widened by `margin`
// on each side (side at least min_side), the first at 45°, so with 4 cameras
// they sit at the square's corners; they are height_above_aim above the aim
// point (the square's centre at aim_height) and look at it, image up = world up.
// One focal length for all: the largest that keeps the region (z from 0 to its
// top) inside every image with image_margin of the half-size to spare.
// Cameras are named C1, C2, ...
//
// Frames: --first F is the first clip frame, --every N keeps every N-th frame
// (0: round(rate/60 Hz), HumanEva's rate: 2 for the 120 Hz CMU clips, 1 for the
// 30 Hz Bandai clips), --count M the number of output frames (0: all).
#pragma once

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/progress.hpp>

#include <array>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace kcgmm {

using Triangle = std::array<int, 3>;

// ---------------------------------------------------------------------------
// The MakeHuman body.

struct MakeHumanBone {
  std::string name;
  int parent = -1;                                // index into MakeHumanBody::bones, −1 for the root
  Vec3 head = Vec3::Zero(), tail = Vec3::Zero();  // rest joint positions (m, kcgmm world)
};

struct SkinWeight {
  int bone = 0;
  double weight = 0;
};

struct MakeHumanBody {
  std::string directory;
  // The skin (group `body`), rest pose, metres, kcgmm world.
  std::vector<Vec3> vertices;
  std::vector<int> obj_index;       // each vertex's 0-based index among base.obj's `v` lines
  std::vector<Triangle> triangles;  // the body's faces, quads split along their first diagonal
  // Parents precede children.
  std::vector<MakeHumanBone> bones;
  // Per vertex, the bones that move it, weights summing to 1.
  std::vector<std::vector<SkinWeight>> weights;

  int bone_index(const std::string& name) const;  // −1 when absent
  // The bone with the largest weight on each vertex.
  std::vector<int> dominant_bones() const;
};

// Reads directory/base.obj, default.mhskel and default_weights.mhw. Throws
// InputError naming the file (and line for the OBJ) for anything missing or
// inconsistent: a bone whose parent is unknown or comes in a cycle, a joint
// or weight that names a vertex outside the mesh, a skin vertex without weight.
MakeHumanBody load_makehuman(const std::string& directory);
// KCGMM_MAKEHUMAN_DIR when set, else data/mesh/makehuman in the source tree.
std::string default_makehuman_directory();

// Bone b's world rotation relative to rest (G_b) and posed head (p_b).
struct SkeletonPose {
  std::vector<Mat3> rotations;
  std::vector<Vec3> heads;
};

// Every rotation the identity, every head at rest.
SkeletonPose rest_skeleton(const MakeHumanBody& body);
// Rigid forward kinematics (see above): rotations[b] for every bone, the root
// bone's head placed at `root_head`. Throws OptionError for a size
// mismatch.
SkeletonPose pose_skeleton(const MakeHumanBody& body, const std::vector<Mat3>& rotations, const Vec3& root_head);
// Linear blend skinning of the skin vertices.
std::vector<Vec3> skin(const MakeHumanBody& body, const SkeletonPose& pose);
// The posed position of a bone's tail.
Vec3 bone_tail(const MakeHumanBody& body, const SkeletonPose& pose, int bone);
// The 15 HumanEva joints of the posed skeleton (see above).
std::map<std::string, Vec3> makehuman_humaneva_joints(const MakeHumanBody& body, const SkeletonPose& pose);

// ---------------------------------------------------------------------------
// Retargeting a BVH clip onto MakeHuman.

enum class RetargetCalibration { automatic, rest, average };

struct RetargetOptions {
  RetargetCalibration calibration = RetargetCalibration::automatic;
  double clip_scale = 0;                       // metres per clip unit; 0: guess_scale(clip)
  [[nodiscard]] std::string validate() const;  // the reason, naming the field; empty when valid
};

// The anatomical segments, in this order.
const std::vector<std::string>& body_segment_names();

class BvhRetargeter {
 public:
  // Throws InputError(clip.file, ...) when the clip has no known HumanEva
  // naming or lacks a point the segments need.
  BvhRetargeter(const MakeHumanBody& body, const BvhClip& clip, const RetargetOptions& options = {});

  // MakeHuman's skeleton for a clip frame: pelvis point at scale()·(the clip's
  // hip midpoint), no ground correction. Throws OptionError for a bad frame.
  SkeletonPose pose(std::size_t frame) const;
  // Every MakeHuman bone's world rotation for the frame (before FK).
  std::vector<Mat3> bone_rotations(std::size_t frame) const;
  // The clip's anatomical frame F_s(t) of each segment (world), body_segment_names order.
  std::vector<Mat3> clip_segment_frames(std::size_t frame) const;
  // The clip's HumanEva joints in metres (kcgmm world), unscaled.
  std::map<std::string, Vec3> clip_joints(std::size_t frame) const;

  double scale() const { return scale_; }            // MakeHuman leg length / the clip's
  double clip_scale() const { return clip_scale_; }  // metres per clip unit used
  bool rest_calibrated() const { return rest_calibrated_; }
  const std::string& naming() const { return naming_; }
  // L_s per segment (see above).
  const std::vector<Mat3>& local_frames() const { return local_frames_; }

  struct Data;

 private:
  const MakeHumanBody* body_;
  const BvhClip* clip_;
  double clip_scale_ = 1, scale_ = 1;
  bool rest_calibrated_ = false;
  std::string naming_;
  std::vector<Mat3> local_frames_;
  std::shared_ptr<const Data> data_;
};

// The body model posed from 15 HumanEva joints (metres): torso up from pelvis
// to thorax and across from the hip and shoulder axes, head from thorax to head,
// each limb along its joint pair; the elbow and knee hinge axes follow the plane
// of the bend (the trunk's lateral axis when the limb is straight), so the
// revolute joints hold exactly and the pose satisfies every joint constraint
// (c_s = 0). The pelvis site lands on joints["pelvis"]. Throws InputError when
// the model lacks a segment or site of models/body.yaml or a joint is missing.
Pose pose_model_from_joints(const Model& model, const std::map<std::string, Vec3>& joints);

// ---------------------------------------------------------------------------
// Rendering.

// Per-camera renderer: pixel centres undistorted once.
class CameraRenderer {
 public:
  explicit CameraRenderer(Camera camera, double near = 0.01);
  const Camera& camera() const { return camera_; }

  // 8-bit mask (255 where a pixel centre's ray passes through any triangle in
  // front of the camera); triangles with a vertex at or behind `near` are skipped.
  Image silhouette(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles) const;
  // Adds the coverage to `mask` (same size) with value `value`.
  void cover(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles, Image& mask,
             std::uint8_t value = 255) const;
  // Depth-buffered colours: per-vertex RGB in [0, 1] interpolated; writes
  // `image` (RGB) and `mask` (1 channel, 255 where drawn).
  void shade(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles,
             const std::vector<Vec3>& vertex_colors, Image& image, Image& mask) const;
  // Normalised coordinates of pixel (col, row)'s centre.
  Vec2 normalised(int col, int row) const;

 private:
  Camera camera_;
  double near_;
  std::vector<double> nx_, ny_;  // per pixel
};

struct SceneOptions {
  Vec3 light = Vec3(0.35, 0.25, 1.0);          // towards the key light (normalised when used)
  double ambient = 0.4;                        // shade = ambient + (1 − ambient)·max(0, n·l)
  double shadow_factor = 0.55;                 // floor brightness in the subject's shadow
  double image_noise = 0.0;                    // ± grey levels of uniform noise on frames
  double tile = 0.5;                           // floor tile (m)
  Bounds room;                                 // floor (min z), walls and ceiling; synthesize_body sets it
  [[nodiscard]] std::string validate() const;  // the reason, naming the field; empty when valid
};

// The empty room seen by `renderer`'s camera; `floor` (optional) gets 255
// where the pixel sees the floor.
Image render_background(const CameraRenderer& renderer, const SceneOptions& scene, Image* floor = nullptr);

// ---------------------------------------------------------------------------
// The rig.

struct RigOptions {
  int cameras = 4;
  int width = 656, height = 490;
  double aim_height = 1.0;                     // m
  double height_above_aim = 1.3;               // m, camera height above the aim point
  double margin = 1.5;                         // m added around the subject's box on each side
  double min_side = 3.0;                       // m, the smallest square
  double image_margin = 0.05;                  // fraction of the half-image kept free
  std::array<double, 5> distortion{};          // k1, k2, p1, p2, k3 for every camera
  [[nodiscard]] std::string validate() const;  // the reason, naming the field; empty when valid
};

// Cameras around `subject` (the box the subject moves in, metres, Z up).
// Throws OptionError for bad options or an empty box.
std::vector<Camera> make_rig(const Bounds& subject, const RigOptions& options = {});

// ---------------------------------------------------------------------------
// The sequence.

enum class SynthBodyKind { mesh, model };

struct BodySynthOptions {
  std::string motion;  // BVH file (required)
  SynthBodyKind body = SynthBodyKind::mesh;
  int first = 0;   // first clip frame
  int every = 0;   // keep every N-th frame; 0: round(rate / 60 Hz), at least 1
  int frames = 0;  // output frames; 0: as many as the clip has
  std::string makehuman = default_makehuman_directory();
  std::string model = "body";  // built-in name or file (model mode)
  RetargetOptions retarget;
  RigOptions rig;
  SceneOptions scene;
  bool images = true;                          // colour frames and backgrounds too
  int threads = 0;                             // OpenMP threads over frames, 0: the default
  [[nodiscard]] std::string validate() const;  // the reason, naming the field; empty when valid
};

struct BodySynthReport {
  std::string directory, motion, body, naming;
  std::size_t clip_frames = 0;  // in the clip
  int first = 0, every = 1;
  double clip_rate = 0, output_rate = 0;  // Hz
  double scale = 1;                       // body size / clip size
  bool rest_calibrated = false;           // mesh: L_s from the clip's rest pose
  double ground_shift = 0;                // m, the constant lift
  // The lowest skin point of each frame after the lift, over the frames:
  // lowest_range[0] < 0 is how deep the deepest frame sinks into the floor,
  // lowest_range[1] how high the highest frame floats (a jump's apex).
  std::array<double, 2> lowest_range{0, 0};
  Bounds subject;  // box of the subject over the clip
  std::vector<Camera> cameras;
  std::size_t frames = 0;
  double mean_subject_fraction = 0;   // of the image, over cameras and frames
  std::size_t border_frames = 0;      // frames whose silhouette touches an image border
  std::size_t empty_silhouettes = 0;  // (frame, camera) pairs with no subject pixel
  double seconds = 0;
  std::vector<std::string> warnings;
};

// Writes the whole layout (see the top) into `directory` (created if needed).
// Stale frame files of a longer earlier run (six-digit PNG names beyond the new
// count) are removed. Throws OptionError for bad options, InputError for an
// unreadable clip/mesh/model or an unwritable file.
BodySynthReport synthesize_body(const std::string& directory, const BodySynthOptions& options,
                                const ProgressCallback& progress = {});

}  // namespace kcgmm
