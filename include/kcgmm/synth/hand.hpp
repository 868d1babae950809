// Synthetic voxel sequences with exact ground truth (paper, section 4).
//
// The paper's hand experiment: "a cylinder of voxels is positioned in the space
// described by the body model. A sequence of 430 voxel images were generated of
// fingers bending from 0 to 90 degrees in a wave-like pattern while the palm also
// rotated ... the hand closes to a fist twice." The model itself makes the voxels,
// so the only error left is the tracker's.
//
// Pipeline: a motion (joint angles per frame, kinematics.hpp) → forward
// kinematics → a pose → voxelize() → one binvox file per frame, plus the pose's
// record (joints, sites, segments) as the truth line of that frame.
//
// Voxelization. Every segment is the solid of its Shape (a filled cylinder,
// ellipsoid or box) placed by the pose: a voxel is occupied when its centre c
// satisfies shape.contains(R_iᵀ (c − μ_i)) for some segment i. The grid lies on
// the world lattice (voxel corners at integer multiples of voxel_size, so every
// frame of a sequence shares one lattice) and covers the union of the segments'
// bounding boxes plus a margin of 2 empty voxels on each side.
//
// Motions (all angles clamped into each Joint::range, radians; a joint without a
// range gets ±20° per degree of freedom):
//   wave_motion:   the paper's sequence for the hand model (joint names as in
//                  models/hand.yaml). Fingers flex 0–90° (MCP, PIP; DIP up to its
//                  range), index first and each next finger a few frames later,
//                  in two cycles, so the hand closes to a fist twice; the thumb
//                  folds in after the fingers; the palm rotates ±40° about its own
//                  y axis (the forearm axis) and tilts ±15° about its x axis.
//                  Frame 0 is the open hand with the palm at rest.
//   random_motion: every degree of freedom (each joint angle, the root rotation
//                  vector, the root translation) is a sum of three sinusoids with
//                  random periods in [60, 240] frames, phases and weights drawn
//                  from the seed, mapped onto the DOF's range (root: ±0.5 rad
//                  about each palm axis, ±2 cm). Smooth: no DOF changes by more
//                  than π·(range width)/60 per frame. Same seed, same motion, on
//                  every platform (own bit-exact generator, no <random>
//                  distributions).
//   bvh_hand_motion: a ManipNet hand clip (WRIST, THUMB_CMC_FE > THUMB_CMC_AA >
//                  THUMB_MCP_FE > THUMB_IP_FE, INDEX..PINKY _MCP > _PIP_FE >
//                  _DIP_FE) retargeted onto the hand model; see bvh_hand.cpp for
//                  the mapping.
#pragma once

#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace kcgmm {

// 2^27 voxels: 128 MiB for the dense grid; binvox pads to a cube, so the limit
// applies to max(nx, ny, nz)³.
inline constexpr std::size_t kMaxSynthVoxels = std::size_t(1) << 27;
inline constexpr int kVoxelMargin = 2;

// Throws OptionError when voxel_size is not finite and positive, when the pose
// is not finite, or when the cube max(nx, ny, nz)³ would exceed max_voxels.
VoxelGrid voxelize(const Model& model, const Pose& pose, double voxel_size, std::size_t max_voxels = kMaxSynthVoxels);

// The grid voxelize() would allocate (dims and origin, `occupied` left empty),
// computed from the segments' bounding boxes alone; same checks.
VoxelGrid voxel_grid_bounds(const Model& model, const Pose& pose, double voxel_size,
                            std::size_t max_voxels = kMaxSynthVoxels);

// The range of every joint's angles (radians), in the order of JointAngles::angles:
// Joint::range, or ±20° per DOF when the model gives none.
std::vector<std::vector<std::array<double, 2>>> joint_ranges(const Model& model);
// Each angle clamped into its range.
JointAngles clamp_to_ranges(const Model& model, JointAngles q);

// The paper's wave (see above). Throws OptionError when the model lacks a joint
// of the hand (thumb_cmc ... little_dip) or frames < 1.
std::vector<JointAngles> wave_motion(const Model& model, int frames = 430);
// Works for any model. Throws OptionError when frames < 1.
std::vector<JointAngles> random_motion(const Model& model, int frames, std::uint64_t seed);

// The clip's first `frames` frames (0: all) retargeted onto the hand model.
// Throws InputError(clip.file, ...) when the clip is not a ManipNet hand, and
// OptionError when the model lacks a hand joint or its "wrist" site.
std::vector<JointAngles> bvh_hand_motion(const Model& model, const BvhClip& clip, int frames = 0);
// Reads the file with read_bvh first (InputError naming it when unreadable).
std::vector<JointAngles> bvh_hand_motion(const Model& model, const std::string& bvh_path, int frames = 0);

struct SynthOptions {
  int frames = 0;               // 0: the motion's default (430 for wave and random, the whole clip for a BVH)
  double voxel_size = 0.005;    // voxel edge (m); the paper's 0.5 cm
  std::string motion = "wave";  // "wave", "random" or the path of a .bvh file
  std::uint64_t seed = 1;       // random motion only
  std::string model = "hand";   // built-in model name or model file (see model_file.hpp)
  std::size_t max_voxels = kMaxSynthVoxels;  // per frame, see voxelize()

  // The reason the options are invalid, naming the field (frames < 0 or
  // ≥ 100000, voxel size not finite and positive, empty motion or model); empty
  // when valid.
  [[nodiscard]] std::string validate() const;
  // Whether `motion` names a BVH file rather than a built-in motion.
  bool motion_is_bvh() const;
};

// The motion SynthOptions asks for, on `model`. Throws OptionError for an unknown
// motion name, InputError for an unreadable BVH file.
std::vector<JointAngles> make_motion(const Model& model, const SynthOptions& options);

struct SynthFrame {
  long index = 0;
  std::string path;  // the binvox file written
  std::array<int, 3> dims{0, 0, 0};
  std::size_t occupied = 0;  // occupied voxels
};

struct SynthReport {
  std::string directory, model, motion;
  double voxel_size = 0;
  std::vector<SynthFrame> frames;
  std::size_t min_occupied = 0, max_occupied = 0;
  double mean_occupied = 0;
  double seconds = 0;  // wall time; synthesize() includes loading the model and making the motion
};

// Called after each frame is on disk (done = frames written so far).
using SynthProgress = std::function<void(const SynthFrame& frame, std::size_t done, std::size_t total)>;

// Writes the sequence of `motion` on `model` into `directory` (created if
// needed):
//   directory/frames/000000.binvox ...   one voxel image per frame
//   directory/truth.jsonl                one kcgmm.pose/1 line per frame (exact pose)
//   directory/init.json                  frame 0's truth line: the paper's
//                                        "manually sized and positioned" start
// Every frame's grid is checked against max_voxels before anything is written;
// frames are then written one by one (streaming), each binvox file and truth
// line on disk before `progress` is called. Frame files of an earlier, longer run
// (six-digit names beyond the new count) are removed so the directory holds
// exactly this sequence. Throws OptionError for bad options, InputError when a
// file cannot be written.
// With frame_rate > 0 every truth record gets "time" = frame / frame_rate (s).
SynthReport write_sequence(const std::string& directory, const Model& model, const std::vector<JointAngles>& motion,
                           double voxel_size, const SynthProgress& progress = {},
                           std::size_t max_voxels = kMaxSynthVoxels, double frame_rate = 0);
// Resolves options.model, makes the motion and writes it; a BVH motion's truth
// records carry the clip's "time" (BvhClip::frame_rate()).
SynthReport synthesize(const std::string& directory, const SynthOptions& options, const SynthProgress& progress = {});

}  // namespace kcgmm
