// The limb search's silhouette agreement (silhouette_agreement.hpp): the
// silhouettes of a pose agree best with that pose, less with the arm moved;
// read from a folder by the voxel frames' names, the same values; a missing
// mask names its file.
#include <kcgmm/carve/model_mask.hpp>
#include <kcgmm/carve/silhouette_agreement.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>

#include <gtest/gtest.h>

#include <filesystem>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

// A camera at `position` looking at `target`, world Z up (OpenCV axes).
Camera look_at(const std::string& name, const Vec3& position, const Vec3& target) {
  Camera c;
  c.name = name;
  c.width = 320;
  c.height = 240;
  c.K << 260, 0, 159.5, 0, 260, 119.5, 0, 0, 1;
  const Vec3 forward = (target - position).normalized();
  const Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
  c.R.row(0) = right;
  c.R.row(1) = forward.cross(right);
  c.R.row(2) = forward;
  c.t = -c.R * position;
  return c;
}

struct Scene {
  Model body = resolve_model("body");
  std::vector<Camera> cameras;
  Pose truth, moved;
  Scene() {
    const Vec3 centre(0, 0, 1.0);
    for (int i = 0; i < 4; ++i) {
      const double a = 0.4 + i * 1.5707963267948966;
      cameras.push_back(
          look_at("C" + std::to_string(i + 1), centre + Vec3(3 * std::cos(a), 3 * std::sin(a), 0.3), centre));
    }
    JointAngles q = zero_angles(body);
    q.root_center = centre;
    const int shoulder = body.joint_index("left_shoulder");
    q.angles[shoulder][1] = -0.8;  // the arm held out sideways
    truth = forward_kinematics(body, q);
    q.angles[shoulder][1] = 0.0;  // the arm down along the torso instead
    moved = forward_kinematics(body, q);
  }
  std::vector<Image> masks(const Pose& pose) const {
    std::vector<Image> out;
    for (const Camera& c : cameras) out.push_back(project_model_mask(body, pose, c));
    return out;
  }
};

TEST(SilhouetteAgreement, ThePoseTheSilhouettesShowAgreesBestWithThem) {
  const Scene s;
  const std::vector<Image> seen = s.masks(s.truth);
  int calls = 0;
  const ImageAgreement agree = silhouette_agreement(s.body, s.cameras, [&](std::size_t index) {
    EXPECT_EQ(index, 7u);
    ++calls;
    return seen;
  });
  const double right = agree(7, s.truth), wrong = agree(7, s.moved);
  std::printf("mean IoU: the pose shown %.4f, the arm moved %.4f\n", right, wrong);
  EXPECT_DOUBLE_EQ(right, 1.0);
  EXPECT_LT(wrong, right - 0.02);
  EXPECT_EQ(calls, 2);
  // An independent mean of the four IoUs.
  double sum = 0;
  for (std::size_t c = 0; c < s.cameras.size(); ++c)
    sum += mask_iou(project_model_mask(s.body, s.moved, s.cameras[c]), seen[c]);
  EXPECT_NEAR(wrong, sum / 4, 1e-12);
  EXPECT_THROW(silhouette_agreement(s.body, s.cameras, {}), OptionError);
}

TEST(SilhouetteAgreement, ACachedFramesMasksAreReadOnceWhileItIsAskedFor) {
  const Scene s;
  std::vector<std::size_t> read;
  const FrameMasks cached = last_frame_cached([&](std::size_t index) {
    read.push_back(index);
    return s.masks(index == 0 ? s.truth : s.moved);
  });
  const ImageAgreement agree = silhouette_agreement(s.body, s.cameras, cached);
  const double a = agree(0, s.truth), b = agree(0, s.moved), c = agree(1, s.moved), d = agree(0, s.truth);
  EXPECT_EQ(read, (std::vector<std::size_t>{0, 1, 0}));
  EXPECT_DOUBLE_EQ(a, 1.0);
  EXPECT_LT(b, a);
  EXPECT_DOUBLE_EQ(c, 1.0);
  EXPECT_EQ(d, a);
  EXPECT_THROW(last_frame_cached({}), OptionError);
}

// Frames named by their voxel files, as open_frames gives them.
class NamedFrames : public FrameSource {
 public:
  explicit NamedFrames(std::vector<std::string> names) : names_(std::move(names)) {}
  std::size_t size() const override { return names_.size(); }
  std::string name(std::size_t index) const override { return names_.at(index); }
  PointSet load(std::size_t) const override { return {}; }

 private:
  std::vector<std::string> names_;
};

TEST(SilhouetteAgreement, FromAFolderTheMasksAreTheFramesNamesAndAMissingOneIsNamed) {
  const Scene s;
  const fs::path dir = fs::temp_directory_path() / "kcgmm_silhouette_agreement_test";
  fs::remove_all(dir);
  const std::vector<Image> shown[] = {s.masks(s.truth), s.masks(s.moved)};
  const char* stems[] = {"walk_0001", "walk_0002"};
  for (std::size_t c = 0; c < s.cameras.size(); ++c) {
    fs::create_directories(dir / s.cameras[c].name);
    for (int f = 0; f < 2; ++f)
      write_png((dir / s.cameras[c].name / (std::string(stems[f]) + ".png")).string(), shown[f][c]);
  }
  const NamedFrames frames({"/x/frames/walk_0001.binvox", "/x/frames/walk_0002.binvox", "/x/frames/walk_0003.binvox"});
  const ImageAgreement agree = silhouette_agreement_from_folder(s.body, s.cameras, dir.string(), frames);
  EXPECT_DOUBLE_EQ(agree(0, s.truth), 1.0);
  EXPECT_DOUBLE_EQ(agree(1, s.moved), 1.0);
  EXPECT_LT(agree(1, s.truth), 0.98);
  try {
    agree(2, s.truth);
    ADD_FAILURE() << "no error for a missing mask";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("walk_0003.png"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace kcgmm
