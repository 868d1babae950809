#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <gtest/gtest.h>

#include "io/test_scratch.hpp"

#include <filesystem>
#include <random>
#include <set>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

// A binvox frame with `n` occupied voxels along x, so the frame is identified by
// its point count.
void write_frame(const std::string& path, int n) {
  VoxelGrid grid;
  grid.dims = {16, 1, 1};
  grid.voxel_size = 0.01;
  grid.occupied.assign(16, 0);
  for (int i = 0; i < n; ++i) grid.occupied[grid.index(i, 0, 0)] = 1;
  write_binvox(path, grid);
}

std::vector<std::string> names(const FrameSource& source) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < source.size(); ++i) out.push_back(fs::path(source.name(i)).filename().string());
  return out;
}

TEST(Frames, DirectoryListsKnownExtensionsInNaturalNameOrder) {
  test::ScratchDir dir("kcgmm_frames_dir");
  write_frame(dir.file("frame10.binvox"), 10);
  write_frame(dir.file("frame9.binvox"), 9);
  write_frame(dir.file("frame1.BINVOX"), 1);
  write_frame(dir.file("frame2.binvox"), 2);
  dir.write("notes.txt", "not a frame");
  dir.write("frame3.json", "{}");
  fs::create_directories(dir.path() / "frame5.binvox");  // a directory, not a frame

  const auto source = open_frames(dir.path().string());
  EXPECT_EQ(names(*source),
            (std::vector<std::string>{"frame1.BINVOX", "frame2.binvox", "frame9.binvox", "frame10.binvox"}));
  const std::size_t expected_points[] = {1, 2, 9, 10};
  for (std::size_t i = 0; i < source->size(); ++i) {
    const PointSet p = source->load(i);
    EXPECT_EQ(p.size(), expected_points[i]);
    EXPECT_EQ(p.source, source->name(i));
  }
}

TEST(Frames, ZeroPaddedNamesSortAsWritten) {
  test::ScratchDir dir("kcgmm_frames_padded");
  for (int i : {3, 0, 12, 1}) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.binvox", i);
    write_frame(dir.file(name), i + 1);
  }
  const auto source = open_frames(dir.path().string());
  EXPECT_EQ(names(*source),
            (std::vector<std::string>{"000000.binvox", "000001.binvox", "000003.binvox", "000012.binvox"}));
}

TEST(Frames, GlobSelectsMatchingFramesSorted) {
  test::ScratchDir dir("kcgmm_frames_glob");
  write_frame(dir.file("a_2.binvox"), 2);
  write_frame(dir.file("a_1.binvox"), 1);
  write_frame(dir.file("b_1.binvox"), 3);
  const auto source = open_frames((dir.path() / "a_*.binvox").string());
  EXPECT_EQ(names(*source), (std::vector<std::string>{"a_1.binvox", "a_2.binvox"}));
  EXPECT_EQ(source->load(1).size(), 2u);
}

TEST(Frames, EmptyDirectoryMissingPathAndUnmatchedGlobAreInputErrors) {
  test::ScratchDir dir("kcgmm_frames_empty");
  dir.write("readme.txt", "x");
  auto expect_error = [](const std::string& arg, const std::string& reason) {
    try {
      open_frames(arg);
      ADD_FAILURE() << arg << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), arg);
      EXPECT_NE(e.reason().find(reason), std::string::npos) << e.what();
    }
  };
  expect_error(dir.path().string(), "no frame files");
  expect_error((dir.path() / "missing").string(), "no such file or directory");
  expect_error((dir.path() / "*.binvox").string(), "no files match");
  expect_error((dir.path() / "*.txt").string(), "none is a frame file");
  expect_error(dir.file("readme.txt"), "unknown frame format '.txt'");
}

TEST(Frames, SingleFileIsAOneFrameSequence) {
  test::ScratchDir dir("kcgmm_frames_single");
  write_frame(dir.file("only.binvox"), 4);
  const auto source = open_frames(dir.file("only.binvox"));
  ASSERT_EQ(source->size(), 1u);
  EXPECT_EQ(source->load(0).size(), 4u);
}

TEST(Frames, FramesAreReadLazilyAtLoad) {
  test::ScratchDir dir("kcgmm_frames_lazy");
  write_frame(dir.file("0.binvox"), 1);
  write_frame(dir.file("1.binvox"), 1);
  const auto source = open_frames(dir.path().string());
  // Changed and broken after open_frames: load() sees the file as it is now.
  write_frame(dir.file("0.binvox"), 7);
  dir.write("1.binvox", "#binvox 1\ngarbage\n");
  EXPECT_EQ(source->load(0).size(), 7u);
  try {
    source->load(1);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), dir.file("1.binvox"));
  }
}

TEST(Frames, ReadFrameRejectsUnknownExtensionAndNonFinitePoints) {
  test::ScratchDir dir("kcgmm_frames_bad");
  const std::string txt = dir.write("points.dat", "1 2 3\n");
  EXPECT_THROW(read_frame(txt), InputError);
  // translate + scale overflow float: the centre is not finite.
  const std::string huge = dir.write(
      "huge.binvox", std::string("#binvox 1\ndim 1 1 1\ntranslate 1e300 0 0\nscale 1\ndata\n") + char(1) + char(1));
  try {
    read_frame(huge);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("not finite"), std::string::npos) << e.what();
  }
  FrameReadOptions bad;
  bad.voxel_size = -1;
  EXPECT_THROW(read_frame(huge, bad), OptionError);
}

TEST(Frames, SubsamplingIsDeterministicBoundedAndKeepsTheShape) {
  // A solid 40×20×10 box of voxel centres, 8000 points.
  VoxelGrid grid;
  grid.dims = {40, 20, 10};
  grid.voxel_size = 0.01;
  grid.origin = Vec3(0.5, -0.2, 1.0);
  grid.occupied.assign(8000, 1);
  const PointSet all = grid.to_points();
  const PointSet sub = subsample_points(all, 1500);
  // Cells of 2 voxels: 20×10×5 = 1000 cells of 8 points each (1 voxel would be 8000).
  EXPECT_EQ(sub.size(), 1000u);
  EXPECT_EQ(sub.voxel_size, 0.02);
  // Cell centroids keep the mean of a uniformly filled box.
  double mx = 0, my = 0, mz = 0;
  for (std::size_t n = 0; n < sub.size(); ++n) mx += sub.x[n], my += sub.y[n], mz += sub.z[n];
  EXPECT_NEAR(mx / sub.size(), 0.5 + 0.2, 1e-5);
  EXPECT_NEAR(my / sub.size(), -0.2 + 0.1, 1e-5);
  EXPECT_NEAR(mz / sub.size(), 1.0 + 0.05, 1e-5);
  const PointSet again = subsample_points(all, 1500);
  EXPECT_EQ(again.x, sub.x);
  EXPECT_EQ(again.z, sub.z);
  // Each kept point is the centroid of a 2×2×2 block: x = 0.5 + 0.01 + 0.02·m.
  for (std::size_t n = 0; n < sub.size(); ++n) {
    const double u = (sub.x[n] - 0.51) / 0.02;  // block centroids 0.51, 0.53, ...
    EXPECT_NEAR(u, std::round(u), 1e-3) << n;
  }
  EXPECT_EQ(subsample_points(all, 0).size(), all.size());
  EXPECT_EQ(subsample_points(all, 8000).size(), all.size());

  // Through read_frame.
  test::ScratchDir dir("kcgmm_frames_subsample");
  write_binvox(dir.file("box.binvox"), grid);
  FrameReadOptions options;
  options.max_points = 1500;
  const PointSet read = read_frame(dir.file("box.binvox"), options);
  EXPECT_EQ(read.size(), sub.size());
}

}  // namespace
}  // namespace kcgmm
