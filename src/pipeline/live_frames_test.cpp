// LiveFrames against the staged route it replaces (carve_sequence's binvox
// files read back by open_frames), on the capture sample's masks: the same
// names and bit-identical points, serial and threaded; the tracker's access
// pattern (look-ahead, frames read early and again); a bad frame.
#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/pipeline/pipeline.hpp>

#include <gtest/gtest.h>

#include "io/test_scratch.hpp"

#include <filesystem>
#include <fstream>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;
const std::string kSample = "data/capture-sample";

// The staged route once for the whole test program.
const FrameSource& staged_frames(const std::string& out) {
  static std::unique_ptr<FrameSource> frames;
  if (!frames) {
    carve_sequence(read_cameras(kSample + "/cameras.json"), kSample + "/silhouettes", out, std::nullopt,
                   CarveOptions{});
    frames = open_frames(out);
  }
  return *frames;
}

void expect_same(const PointSet& a, const PointSet& b) {
  ASSERT_EQ(a.size(), b.size()) << a.source;
  EXPECT_EQ(a.x, b.x) << a.source;
  EXPECT_EQ(a.y, b.y) << a.source;
  EXPECT_EQ(a.z, b.z) << a.source;
  EXPECT_EQ(a.voxel_size, b.voxel_size) << a.source;
  EXPECT_EQ(a.source, b.source);
}

std::unique_ptr<LiveFrames> live(const std::string& frames_dir, LiveFramesOptions options,
                                 const std::string& masks = kSample + "/silhouettes") {
  MaskInput input;
  input.silhouettes_dir = masks;
  options.frames_dir = frames_dir;
  return std::make_unique<LiveFrames>(read_cameras(kSample + "/cameras.json"), input, std::nullopt, CarveOptions{},
                                      SilhouetteOptions{}, options);
}

class LiveFramesTest : public ::testing::Test {
 protected:
  static test::ScratchDir& scratch() {
    static test::ScratchDir dir("live_frames_test");
    return dir;
  }
  std::string frames_dir() const { return scratch().file("frames"); }
  const FrameSource& staged() const { return staged_frames(frames_dir()); }
};

TEST_F(LiveFramesTest, GivesTheStagedRoutesNamesAndPointsBitForBitSerialAndThreaded) {
  const FrameSource& reference = staged();
  ASSERT_EQ(reference.size(), 40u);
  for (bool serial : {true, false}) {
    LiveFramesOptions options;
    options.serial = serial;
    options.workers = 2;
    options.depth = 1;  // the reader held back hardest
    const auto frames_ptr = live(frames_dir(), options);
    LiveFrames& frames = *frames_ptr;
    ASSERT_EQ(frames.size(), reference.size());
    EXPECT_EQ(frames.workers(), serial ? 0 : 2);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      EXPECT_EQ(frames.name(k), reference.name(k));
      expect_same(frames.load(k), reference.load(k));
      const FrameTiming t = frames.timing(k);
      EXPECT_GE(t.ready, t.read_start);
      EXPECT_GE(t.loaded, t.ready);
      frames.release_through(k);
    }
  }
}

TEST_F(LiveFramesTest, FramesReadEarlyAndAgainUntilReleasedAsTheTrackerDoes) {
  const FrameSource& reference = staged();
  LiveFramesOptions options;
  options.workers = 1;
  options.depth = 2;
  auto frames = live(frames_dir(), options);
  // Automatic initialisation: the first ten frames, far past the depth...
  for (std::size_t k = 0; k < 10; ++k) expect_same(frames->load(k), reference.load(k));
  // ... then tracking from frame 0, a recovery look-ahead at frame 3.
  for (std::size_t k = 0; k < 20; ++k) {
    expect_same(frames->load(k), reference.load(k));
    if (k == 3)
      for (std::size_t j = 4; j < 9; ++j) expect_same(frames->load(j), reference.load(j));
    frames->release_through(k);
  }
  EXPECT_THROW(frames->load(5), std::logic_error);  // released
  EXPECT_THROW(frames->load(40), OptionError);
  frames.reset();  // frames 20.. never asked for: the threads stop without them
}

TEST_F(LiveFramesTest, ABadMaskIsAnErrorOfItsFrameAfterEveryEarlierFrame) {
  const FrameSource& reference = staged();
  const fs::path masks = scratch().path() / "masks";
  fs::copy(kSample + "/silhouettes", masks, fs::copy_options::recursive);
  const std::string bad = (masks / "C3" / "000005.png").string();
  std::ofstream(bad, std::ios::binary) << "not a png";
  for (bool serial : {true, false}) {
    LiveFramesOptions options;
    options.serial = serial;
    const auto frames = live(frames_dir(), options, masks.string());
    for (std::size_t k = 0; k < 5; ++k) expect_same(frames->load(k), reference.load(k));
    for (std::size_t k : {5, 6, 5}) {
      try {
        frames->load(k);
        ADD_FAILURE() << "frame " << k << " loaded";
      } catch (const InputError& e) {
        EXPECT_EQ(e.file(), bad);
      }
    }
  }
}

TEST_F(LiveFramesTest, KeepFramesWritesTheStagedRoutesBinvoxFiles) {
  const FrameSource& reference = staged();
  LiveFramesOptions options;
  options.keep_frames = true;
  options.silhouettes_out = scratch().file("unused");
  const std::string kept = scratch().file("kept");
  const auto frames = live(kept, options);
  for (std::size_t k = 0; k < frames->size(); ++k) frames->load(k);
  const auto written = open_frames(kept);
  ASSERT_EQ(written->size(), reference.size());
  for (std::size_t k = 0; k < written->size(); k += 13)
    EXPECT_EQ(test::slurp(written->name(k)), test::slurp(reference.name(k))) << written->name(k);
}

TEST(LiveFramesOptions, BadOptionsAreRefusedNamingTheField) {
  LiveFramesOptions options;
  EXPECT_FALSE(options.validate().empty());  // no frames_dir
  options.frames_dir = "f";
  options.workers = -1;
  EXPECT_FALSE(options.validate().empty());
  options.workers = 0;
  options.keep_frames = true;
  EXPECT_FALSE(options.validate().empty());
}

}  // namespace
}  // namespace kcgmm
