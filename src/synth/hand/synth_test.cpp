// Synthetic data: voxelization against exact volumes and an independent inside
// test, the motions against the paper's description and the joint ranges, the
// ManipNet retargeting against the clip's own bones, and the sequence directory.
#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;
const std::string kManipNet = "data/hand/manipnet/cup1_rightHand.bvh";

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(fs::temp_directory_path() / ("kcgmm_synth_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string str() const { return path_.string(); }
  fs::path operator/(const std::string& s) const { return path_ / s; }

 private:
  fs::path path_;
};

const Model& hand() {
  static const Model m = resolve_model("hand");
  return m;
}

Model one_cylinder(double radius, double length) {
  Model m;
  m.name = "cylinder";
  Segment s;
  s.name = "c";
  s.shape.type = ShapeType::cylinder;
  s.shape.axis = 2;
  s.shape.half_extents = Vec3(radius, radius, length / 2);
  s.lambda = s.shape.second_moments();
  m.segments.push_back(s);
  m.root = 0;
  m.compute_rest_centers(Vec3::Zero());
  return m;
}

std::size_t count_occupied(const VoxelGrid& g) {
  return std::size_t(std::count(g.occupied.begin(), g.occupied.end(), 1));
}

// Inside test written out for the cylinder only (the hand is all cylinders),
// independent of Shape::contains.
bool inside_cylinder(const Shape& s, const Vec3& local) {
  const int a = s.axis, b = (a + 1) % 3, c = (a + 2) % 3;
  const double u = local[b] / s.half_extents[b], v = local[c] / s.half_extents[c];
  return std::abs(local[a]) <= s.half_extents[a] * (1 + 1e-12) && u * u + v * v <= 1 + 1e-12;
}

double width(const std::array<double, 2>& r) { return r[1] - r[0]; }

// --- voxelize -----------------------------------------------------------------

TEST(Voxelize, StraightCylinderCountMatchesVolumeOverVoxelCube) {
  const Model m = one_cylinder(0.01, 0.05);
  const double s = 0.0005;
  const double expected = m.segments[0].shape.volume() / (s * s * s);  // π r² L / s³ ≈ 125 664
  for (const Mat3& R : {Mat3(Mat3::Identity()), so3::axis_angle(Vec3(1, 2, 3).normalized(), 0.7)}) {
    const Pose pose = rest_pose(m, R, Vec3(0.0123, -0.0456, 0.0789));
    const VoxelGrid g = voxelize(m, pose, s);
    EXPECT_NEAR(double(count_occupied(g)) / expected, 1.0, 0.03);
  }
}

TEST(Voxelize, GridLiesOnTheWorldLatticeWithATwoVoxelEmptyMargin) {
  const Model m = one_cylinder(0.01, 0.04);
  const double s = 0.002;
  for (const Vec3& t : {Vec3(0.0011, 0.0123, -0.0071), Vec3(-0.3001, 0.25, 1.0)}) {
    const VoxelGrid g = voxelize(m, rest_pose(m, so3::axis_angle(Vec3::UnitX(), 0.3), t), s);
    for (int a = 0; a < 3; ++a) {
      const double n = g.origin[a] / s;
      EXPECT_NEAR(n, std::round(n), 1e-9) << "origin not on the lattice";
    }
    // Every face has 2 empty layers (the margin), or 3 where the solid's extreme
    // point misses the nearest voxel centre of the outermost layer it could reach.
    auto layer_count = [&](int axis, int index) {
      std::size_t n = 0;
      for (int i = 0; i < g.dims[0]; ++i)
        for (int j = 0; j < g.dims[1]; ++j)
          for (int k = 0; k < g.dims[2]; ++k) {
            const int idx[3] = {i, j, k};
            if (idx[axis] == index && g.occupied[g.index(i, j, k)]) ++n;
          }
      return n;
    };
    for (int a = 0; a < 3; ++a) {
      int low = 0, high = 0;
      while (low < g.dims[a] && layer_count(a, low) == 0) ++low;
      while (high < g.dims[a] && layer_count(a, g.dims[a] - 1 - high) == 0) ++high;
      EXPECT_GE(low, 2);
      EXPECT_LE(low, 3);
      EXPECT_GE(high, 2);
      EXPECT_LE(high, 3);
    }
  }
}

TEST(Voxelize, PosedHandVoxelsAreInsideSegmentsAndInteriorPointsAreOccupied) {
  const Model& m = hand();
  const auto motion = wave_motion(m, 430);
  const double s = 0.003;
  for (int frame : {0, 110, 250}) {
    const Pose pose = forward_kinematics(m, motion[frame]);
    const VoxelGrid g = voxelize(m, pose, s);
    std::size_t occupied = 0;
    for (int i = 0; i < g.dims[0]; ++i)
      for (int j = 0; j < g.dims[1]; ++j)
        for (int k = 0; k < g.dims[2]; ++k) {
          if (!g.occupied[g.index(i, j, k)]) continue;
          ++occupied;
          const Vec3 c = g.center(i, j, k);
          bool inside = false;
          for (int seg = 0; seg < m.num_segments() && !inside; ++seg) {
            const auto& st = pose.components[seg];
            inside = inside_cylinder(m.segments[seg].shape, st.R.transpose() * (c - st.mu));
          }
          ASSERT_TRUE(inside) << "frame " << frame << ": occupied voxel centre outside every segment";
        }
    EXPECT_GT(occupied, 1000u);
    // Points deeper than half a voxel diagonal inside a segment: their voxel's
    // centre is inside too, so the voxel must be occupied.
    std::mt19937 rng(frame);
    std::uniform_real_distribution<double> unit(-1, 1);
    const double inset = s * std::sqrt(3.0) / 2;
    int tested = 0;
    for (int seg = 0; seg < m.num_segments(); ++seg) {
      const Shape& sh = m.segments[seg].shape;
      const int a = sh.axis, b = (a + 1) % 3, c = (a + 2) % 3;
      const double rb = sh.half_extents[b] - inset, rc = sh.half_extents[c] - inset, h = sh.half_extents[a] - inset;
      ASSERT_GT(std::min({rb, rc, h}), 0);
      for (int n = 0; n < 200; ++n) {
        Vec3 local;
        double u, v;
        do {
          u = unit(rng);
          v = unit(rng);
        } while (u * u + v * v > 1);
        local[a] = h * unit(rng);
        local[b] = rb * u;
        local[c] = rc * v;
        const Vec3 p = pose.components[seg].R * local + pose.components[seg].mu;
        const Vec3 idx = (p - g.origin) / s;
        const int i = int(std::floor(idx.x())), j = int(std::floor(idx.y())), k = int(std::floor(idx.z()));
        ASSERT_TRUE(i >= 0 && j >= 0 && k >= 0 && i < g.dims[0] && j < g.dims[1] && k < g.dims[2]);
        EXPECT_TRUE(g.occupied[g.index(i, j, k)]) << m.segments[seg].name << " interior point not occupied";
        ++tested;
      }
    }
    EXPECT_EQ(tested, 200 * m.num_segments());
  }
}

TEST(Voxelize, RefusesBadOrAbsurdVoxelSizes) {
  const Model& m = hand();
  const Pose pose = forward_kinematics(m, zero_angles(m));
  EXPECT_THROW(voxelize(m, pose, 0.0), OptionError);
  EXPECT_THROW(voxelize(m, pose, -0.005), OptionError);
  EXPECT_THROW(voxelize(m, pose, std::nan("")), OptionError);
  try {
    voxelize(m, pose, 1e-6);  // a 0.2 m hand: 200 000³ voxels
    FAIL() << "expected OptionError";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("larger voxel size"), std::string::npos) << e.what();
  }
  EXPECT_THROW(voxel_grid_bounds(m, pose, 1e-4, 1000), OptionError);
}

// --- motions ------------------------------------------------------------------

void expect_within_model_ranges(const Model& m, const std::vector<JointAngles>& motion) {
  for (std::size_t f = 0; f < motion.size(); ++f)
    for (int j = 0; j < m.num_joints(); ++j) {
      const auto& range = m.joints[j].range;
      ASSERT_EQ(range.size(), motion[f].angles[j].size()) << m.joints[j].name;
      for (std::size_t d = 0; d < range.size(); ++d) {
        ASSERT_GE(motion[f].angles[j][d], range[d][0] - 1e-12) << m.joints[j].name << " frame " << f;
        ASSERT_LE(motion[f].angles[j][d], range[d][1] + 1e-12) << m.joints[j].name << " frame " << f;
      }
    }
}

TEST(WaveMotion, Has430FramesWithinTheModelRanges) {
  const auto motion = wave_motion(hand());
  ASSERT_EQ(motion.size(), 430u);
  expect_within_model_ranges(hand(), motion);
}

TEST(WaveMotion, HandClosesToAFistTwiceFromAnOpenStart) {
  const Model& m = hand();
  const auto motion = wave_motion(m);
  const char* fingers[] = {"index", "middle", "ring", "little"};
  auto angle = [&](int f, const std::string& joint) { return motion[f].angles[m.joint_index(joint)][0]; };
  auto fist = [&](int f) {
    for (const char* n : fingers) {
      const std::string s = n;
      const double dip_top = std::min(90 * kDeg, m.joints[m.joint_index(s + "_dip")].range[0][1]);
      if (angle(f, s + "_mcp") < 80 * kDeg || angle(f, s + "_pip") < 80 * kDeg || angle(f, s + "_dip") < 0.9 * dip_top)
        return false;
    }
    return true;
  };
  auto open = [&](int f) {
    for (const char* n : fingers)
      if (angle(f, std::string(n) + "_pip") > 30 * kDeg) return false;
    return true;
  };
  for (const char* n : fingers) EXPECT_EQ(angle(0, std::string(n) + "_pip"), 0.0);
  // Runs of fist frames separated by an open hand.
  int fists = 0;
  bool in_fist = false, opened_since = true;
  for (int f = 0; f < int(motion.size()); ++f) {
    if (fist(f) && !in_fist && opened_since) {
      ++fists;
      in_fist = true;
      opened_since = false;
    }
    if (!fist(f)) in_fist = false;
    if (open(f)) opened_since = true;
  }
  EXPECT_EQ(fists, 2);
  // Wave: the index finger leads the little finger.
  int index_peak = 0, little_peak = 0;
  for (int f = 0; f < 215; ++f) {
    if (angle(f, "index_pip") > angle(index_peak, "index_pip")) index_peak = f;
    if (angle(f, "little_pip") > angle(little_peak, "little_pip")) little_peak = f;
  }
  EXPECT_GT(little_peak - index_peak, 20);
  // The thumb moves too.
  double thumb_ip_max = 0;
  for (int f = 0; f < int(motion.size()); ++f) thumb_ip_max = std::max(thumb_ip_max, angle(f, "thumb_ip"));
  EXPECT_GT(thumb_ip_max, 30 * kDeg);
}

TEST(WaveMotion, PalmRotates) {
  const auto motion = wave_motion(hand());
  double spread = 0;
  for (const auto& a : motion)
    for (const auto& b : motion) spread = std::max(spread, so3::geodesic_angle(a.root_rotation, b.root_rotation));
  EXPECT_GT(spread, 60 * kDeg);  // ±40° about the forearm axis
  EXPECT_LT(spread, 100 * kDeg);
  EXPECT_TRUE(motion[0].root_rotation.isIdentity(1e-12));
}

TEST(RandomMotion, IsDeterministicForASeedAndDiffersAcrossSeeds) {
  const auto a = random_motion(hand(), 100, 7), b = random_motion(hand(), 100, 7), c = random_motion(hand(), 100, 8);
  double diff_same = 0, diff_other = 0;
  for (int f = 0; f < 100; ++f) {
    for (int j = 0; j < hand().num_joints(); ++j)
      for (std::size_t d = 0; d < a[f].angles[j].size(); ++d) {
        diff_same = std::max(diff_same, std::abs(a[f].angles[j][d] - b[f].angles[j][d]));
        diff_other = std::max(diff_other, std::abs(a[f].angles[j][d] - c[f].angles[j][d]));
      }
    diff_same = std::max(diff_same, (a[f].root_rotation - b[f].root_rotation).norm());
    diff_same = std::max(diff_same, (a[f].root_center - b[f].root_center).norm());
  }
  EXPECT_EQ(diff_same, 0.0);
  EXPECT_GT(diff_other, 10 * kDeg);
}

TEST(RandomMotion, StaysInRangeIsSmoothAndExploresTheRanges) {
  const Model& m = hand();
  const auto motion = random_motion(m, 430, 12345);
  ASSERT_EQ(motion.size(), 430u);
  expect_within_model_ranges(m, motion);
  double explored = 0;
  int dofs = 0;
  for (int j = 0; j < m.num_joints(); ++j)
    for (std::size_t d = 0; d < m.joints[j].range.size(); ++d) {
      const double w = width(m.joints[j].range[d]);
      double lo = HUGE_VAL, hi = -HUGE_VAL, step = 0;
      for (std::size_t f = 0; f < motion.size(); ++f) {
        const double v = motion[f].angles[j][d];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        if (f) step = std::max(step, std::abs(v - motion[f - 1].angles[j][d]));
      }
      EXPECT_LE(step, std::numbers::pi * w / 60) << m.joints[j].name;  // the documented bound
      EXPECT_GT(step, 0) << m.joints[j].name;
      explored += (hi - lo) / w;
      ++dofs;
    }
  EXPECT_GT(explored / dofs, 0.5);  // on average half of each range is visited
  double root_step = 0, root_spread = 0, move = 0;
  for (std::size_t f = 1; f < motion.size(); ++f) {
    root_step = std::max(root_step, so3::geodesic_angle(motion[f - 1].root_rotation, motion[f].root_rotation));
    root_spread = std::max(root_spread, so3::geodesic_angle(motion[0].root_rotation, motion[f].root_rotation));
    move = std::max(move, (motion[f].root_center - motion[0].root_center).norm());
  }
  EXPECT_LT(root_step, 3 * kDeg * std::sqrt(3.0));
  EXPECT_GT(root_spread, 20 * kDeg);
  EXPECT_GT(move, 0.01);
}

TEST(Motions, RejectNonHandModelsAndEmptyLengths) {
  Model m = one_cylinder(0.01, 0.05);
  EXPECT_THROW(wave_motion(m), OptionError);
  EXPECT_THROW(wave_motion(hand(), 0), OptionError);
  EXPECT_THROW(random_motion(hand(), 0, 1), OptionError);
  EXPECT_EQ(random_motion(m, 5, 1).size(), 5u);  // random works on any model
}

// --- BVH retargeting ------------------------------------------------------------

struct ManipNetFixture : ::testing::Test {
  static void SetUpTestSuite() {
    clip = new BvhClip(read_bvh(kManipNet));
    motion = new std::vector<JointAngles>(bvh_hand_motion(hand(), *clip, 600));
  }
  static void TearDownTestSuite() {
    delete clip;
    delete motion;
  }
  static BvhClip* clip;
  static std::vector<JointAngles>* motion;
};
BvhClip* ManipNetFixture::clip = nullptr;
std::vector<JointAngles>* ManipNetFixture::motion = nullptr;

TEST_F(ManipNetFixture, AnglesAreWithinRangesAndMove) {
  ASSERT_EQ(motion->size(), 600u);
  expect_within_model_ranges(hand(), *motion);
  for (const char* name : {"thumb_cmc", "thumb_mcp", "index_mcp", "middle_pip", "ring_pip", "little_mcp"}) {
    const int j = hand().joint_index(name);
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const auto& q : *motion) {
      lo = std::min(lo, q.angles[j][0]);
      hi = std::max(hi, q.angles[j][0]);
    }
    EXPECT_GT(hi - lo, 2 * kDeg) << name << " does not move";
    EXPECT_GT(std::max(std::abs(lo), std::abs(hi)), 5 * kDeg) << name << " stays at zero";
  }
}

TEST_F(ManipNetFixture, FingerBonesFollowTheClipsBones) {
  // The clip's bone directions in its wrist frame, mirrored into our palm frame
  // (x = y_wrist, y = −x_wrist, z = −z_wrist: the file is a left-handed Unity
  // capture), against our proximal and middle phalanges.
  const Mat3 M = (Mat3() << 0, 1, 0, -1, 0, 0, 0, 0, -1).finished();
  BvhFkOptions fk;
  fk.z_up = false;
  const Model& m = hand();
  const char* data[] = {"INDEX", "MIDDLE", "RING", "PINKY"};
  const char* ours[] = {"index", "middle", "ring", "little"};
  std::vector<double> errors;
  for (std::size_t f = 0; f < motion->size(); f += 10) {
    const BvhPose bp = forward_kinematics(*clip, f, fk);
    const Mat3 Wt = bp.rotations[clip->find_joint("WRIST")].transpose();
    const Pose pose = forward_kinematics(m, (*motion)[f]);
    const Mat3 palm_t = pose.components[m.root].R.transpose();
    for (int d = 0; d < 4; ++d) {
      const std::string D = data[d], o = ours[d];
      const Vec3 mcp = bp.positions[clip->find_joint(D + "_MCP")], pip = bp.positions[clip->find_joint(D + "_PIP_FE")],
                 dip = bp.positions[clip->find_joint(D + "_DIP_FE")];
      const std::pair<Vec3, std::string> bones[] = {{M * Wt * (pip - mcp), o + "_proximal"},
                                                    {M * Wt * (dip - pip), o + "_middle"}};
      for (const auto& [target, segment] : bones) {
        const int s = m.segment_index(segment);
        const Vec3 axis = palm_t * pose.components[s].R * Vec3::UnitY();  // finger segments lie along y
        errors.push_back(std::acos(std::clamp(axis.dot(target.normalized()), -1.0, 1.0)));
      }
    }
  }
  std::sort(errors.begin(), errors.end());
  // Median within 5°; range limits (abduction ±15–25°) explain the tail.
  EXPECT_LT(errors[errors.size() / 2], 5 * kDeg);
  EXPECT_LT(errors[errors.size() * 3 / 4], 12 * kDeg);
}

TEST_F(ManipNetFixture, ThumbBonesFollowTheClipsThumbWithinItsRange) {
  // Metacarpal: THUMB_CMC_AA → THUMB_MCP_FE, proximal: → THUMB_IP_FE, distal:
  // THUMB_IP_FE's rotation applied to its OFFSET direction. The clip's thumb
  // swings further toward the fingers than the CMC range allows (z ≤ 70°), so the
  // metacarpal is allowed a larger error.
  const Mat3 M = (Mat3() << 0, 1, 0, -1, 0, 0, 0, 0, -1).finished();
  BvhFkOptions fk;
  fk.z_up = false;
  const Model& m = hand();
  const int aa = clip->find_joint("THUMB_CMC_AA"), mcp = clip->find_joint("THUMB_MCP_FE"),
            ip = clip->find_joint("THUMB_IP_FE");
  std::array<std::vector<double>, 3> errors;
  for (std::size_t f = 0; f < motion->size(); f += 10) {
    const BvhPose bp = forward_kinematics(*clip, f, fk);
    const Mat3 Wt = bp.rotations[clip->find_joint("WRIST")].transpose();
    const Pose pose = forward_kinematics(m, (*motion)[f]);
    const Mat3 palm_t = pose.components[m.root].R.transpose();
    const Vec3 targets[3] = {M * Wt * (bp.positions[mcp] - bp.positions[aa]),
                             M * Wt * (bp.positions[ip] - bp.positions[mcp]),
                             M * Wt * bp.rotations[ip] * clip->joints[ip].offset};
    const char* segments[3] = {"thumb_metacarpal", "thumb_proximal", "thumb_distal"};
    for (int b = 0; b < 3; ++b) {
      const Vec3 axis = palm_t * pose.components[m.segment_index(segments[b])].R * Vec3::UnitX();  // thumb along x
      errors[b].push_back(std::acos(std::clamp(axis.dot(targets[b].normalized()), -1.0, 1.0)));
    }
  }
  for (auto& e : errors) std::sort(e.begin(), e.end());
  EXPECT_LT(errors[0][errors[0].size() / 2], 15 * kDeg);
  EXPECT_LT(errors[1][errors[1].size() / 2], 5 * kDeg);
  EXPECT_LT(errors[2][errors[2].size() / 2], 8 * kDeg);
}

TEST_F(ManipNetFixture, WristSiteFollowsTheClipsWrist) {
  // World = the clip's Unity axes with y and z swapped; frame 0 moved to rest.
  const double scale = guess_scale(*clip);
  EXPECT_NEAR(scale, 0.1, 1e-12);  // decimetres
  BvhFkOptions fk;
  fk.z_up = false;
  fk.scale = scale;
  const Model& m = hand();
  const int wrist = [&] {
    for (int s = 0; s < int(m.sites.size()); ++s)
      if (m.sites[s].name == "wrist") return s;
    return -1;
  }();
  ASSERT_GE(wrist, 0);
  const Vec3 w0 = forward_kinematics(*clip, 0, fk).positions[0];
  const Vec3 s0 = site_position(m, forward_kinematics(m, motion->front()), wrist);
  for (std::size_t f = 0; f < motion->size(); f += 50) {
    const Vec3 d = forward_kinematics(*clip, f, fk).positions[0] - w0;
    const Vec3 expected = s0 + Vec3(d.x(), d.z(), d.y());
    EXPECT_LT((site_position(m, forward_kinematics(m, (*motion)[f]), wrist) - expected).norm(), 1e-9);
  }
  // A proper rotation every frame (the two mirror maps cancel).
  for (const auto& q : *motion) ASSERT_TRUE(so3::is_rotation(q.root_rotation, 1e-9));
}

TEST_F(ManipNetFixture, FingersCurlTowardThePalmarSide) {
  // Holding a cup: the fingertips lie on the palmar side (+z of the palm frame).
  const Model& m = hand();
  int palmar = 0, total = 0;
  for (std::size_t f = 0; f < motion->size(); f += 20) {
    const Pose pose = forward_kinematics(m, (*motion)[f]);
    const auto points = named_points(m, pose);
    const Mat3 Rt = pose.components[m.root].R.transpose();
    for (const char* tip : {"index_tip", "middle_tip", "ring_tip", "little_tip"}) {
      const Vec3 local = Rt * (points.at(tip) - pose.components[m.root].mu);
      palmar += local.z() > 0;
      ++total;
    }
  }
  EXPECT_GT(palmar, total * 9 / 10);
}

TEST(BvhHandMotion, RejectsOtherClipsAndTooManyFrames) {
  try {
    bvh_hand_motion(hand(), "data/mocap/cmu/131_02.bvh", 5);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a ManipNet hand"), std::string::npos) << e.what();
  }
  EXPECT_THROW(bvh_hand_motion(hand(), kManipNet, 4001), InputError);
  EXPECT_THROW(bvh_hand_motion(hand(), "/nonexistent/clip.bvh", 5), InputError);
}

// --- sequence directory ----------------------------------------------------------

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::size_t binvox_files(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".binvox";
  return n;
}

TEST(WriteSequence, WritesFramesTruthAndInitForEveryFrame) {
  ScratchDir dir("seq");
  SynthOptions o;
  o.frames = 12;
  o.voxel_size = 0.006;
  std::vector<std::size_t> progress;
  const SynthReport report = synthesize(dir.str(), o, [&](const SynthFrame& f, std::size_t done, std::size_t total) {
    EXPECT_TRUE(fs::exists(f.path));  // on disk before the callback
    EXPECT_EQ(total, 12u);
    progress.push_back(done);
  });
  ASSERT_EQ(report.frames.size(), 12u);
  EXPECT_EQ(progress.back(), 12u);
  EXPECT_EQ(binvox_files(dir / "frames"), 12u);
  ASSERT_TRUE(fs::exists(dir / "frames" / "000011.binvox"));
  const auto truth = lines_of(dir / "truth.jsonl");
  ASSERT_EQ(truth.size(), 12u);
  const auto init = lines_of(dir / "init.json");
  ASSERT_EQ(init.size(), 1u);
  EXPECT_EQ(init[0], truth[0]);

  // Frame 5 read back: the voxels of the truth pose of line 5.
  const Model& m = hand();
  const auto motion = wave_motion(m, 12);
  const Pose pose = forward_kinematics(m, motion[5]);
  const PoseRecord rec = parse_pose_json(truth[5]);
  EXPECT_EQ(rec.frame, 5);
  const Pose from_truth = pose_from_record(m, rec);
  for (int s = 0; s < m.num_segments(); ++s)
    EXPECT_LT((from_truth.components[s].mu - pose.components[s].mu).norm(), 1e-9);
  const VoxelGrid g = read_binvox((dir / "frames" / "000005.binvox").string());
  const VoxelGrid expected = voxelize(m, pose, 0.006);
  EXPECT_EQ(count_occupied(g), count_occupied(expected));
  EXPECT_EQ(count_occupied(g), report.frames[5].occupied);
  EXPECT_LT((g.origin - expected.origin).norm(), 1e-12);

  // A shorter run into the same directory leaves only its own frames.
  o.frames = 5;
  synthesize(dir.str(), o);
  EXPECT_EQ(binvox_files(dir / "frames"), 5u);
  EXPECT_EQ(lines_of(dir / "truth.jsonl").size(), 5u);
}

TEST(WriteSequence, BadOptionsFailBeforeWritingAnything) {
  ScratchDir dir("bad");
  SynthOptions o;
  o.frames = 3;
  o.voxel_size = 0;
  EXPECT_THROW(synthesize((dir / "a").string(), o), OptionError);
  o.voxel_size = 1e-6;
  EXPECT_THROW(synthesize((dir / "b").string(), o), OptionError);
  EXPECT_FALSE(fs::exists(dir / "b"));
  o.voxel_size = 0.005;
  o.motion = "wavy";
  try {
    synthesize((dir / "c").string(), o);
    FAIL() << "expected OptionError";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown motion 'wavy'"), std::string::npos) << e.what();
  }
  o.motion = (dir / "missing.bvh").string();
  EXPECT_THROW(synthesize((dir / "d").string(), o), InputError);
  o.motion = "random";
  o.frames = -1;
  EXPECT_THROW(synthesize((dir / "e").string(), o), OptionError);
}

TEST(WriteSequence, BvhMotionTakesTheFirstNFrames) {
  ScratchDir dir("bvh");
  SynthOptions o;
  o.motion = kManipNet;
  o.frames = 4;
  o.voxel_size = 0.008;
  const SynthReport r = synthesize(dir.str(), o);
  EXPECT_EQ(r.frames.size(), 4u);
  const std::vector<PoseRecord> truth = read_poses((dir / "truth.jsonl").string());
  ASSERT_EQ(truth.size(), 4u);
  // "time" from the clip's Frame Time (ManipNet: 120 Hz).
  const double rate = read_bvh(kManipNet).frame_rate();
  for (const PoseRecord& record : truth) {
    ASSERT_TRUE(record.time.has_value());
    EXPECT_DOUBLE_EQ(*record.time, record.frame / rate);
  }
  EXPECT_GT(r.min_occupied, 100u);
}

}  // namespace
}  // namespace kcgmm
