// .vdb frames: files written here with libopenvdb, read back through read_frame.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/vdb/vdb.hpp>

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include "io/module_loader.hpp"
#include "io/test_scratch.hpp"
#include "vdb/vdb_reader.hpp"

#include <cstdlib>
#include <fstream>
#include <random>
#include <set>
#include <tuple>

namespace kcgmm {
namespace {

const test::ScratchDir& scratch() {
  static const test::ScratchDir dir("kcgmm_vdb_test");
  return dir;
}

void write_grids(const std::string& path, openvdb::GridPtrVec grids) {
  openvdb::initialize();
  openvdb::io::File file(path);
  file.write(grids);
  file.close();
}

std::set<std::tuple<float, float, float>> as_set(const PointSet& p) {
  std::set<std::tuple<float, float, float>> s;
  for (std::size_t n = 0; n < p.size(); ++n) s.emplace(p.x[n], p.y[n], p.z[n]);
  return s;
}

// The reader is registered by the kcgmm::vdb library, as the command line does.
const bool kRegistered = [] {
  kcgmm::register_vdb_frames();
  return true;
}();

TEST(VdbFrames, FloatGridActiveVoxelsAtTheirWorldCentres) {
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setName("density");
  grid->setTransform(openvdb::math::Transform::createLinearTransform(0.01));
  grid->transform().postTranslate(openvdb::Vec3d(1.0, 2.0, 3.0));
  const std::vector<openvdb::Coord> on = {{0, 0, 0}, {5, -3, 2}, {100, 7, -40}};
  auto accessor = grid->getAccessor();
  for (const auto& c : on) accessor.setValue(c, 1.0f);
  accessor.setValueOff(openvdb::Coord(9, 9, 9), 5.0f);  // inactive: not a point
  const std::string path = scratch().file("density.vdb");
  write_grids(path, {grid});

  const PointSet p = read_frame(path);
  EXPECT_EQ(p.source, path);
  EXPECT_DOUBLE_EQ(p.voxel_size, 0.01);
  std::set<std::tuple<float, float, float>> want;
  for (const auto& c : on)
    want.emplace(float(1.0 + 0.01 * c.x()), float(2.0 + 0.01 * c.y()), float(3.0 + 0.01 * c.z()));
  EXPECT_EQ(as_set(p), want);
}

// libopenvdb's reading is a module (io/module_loader.hpp), opened by the first
// .vdb file read. In a fresh process: the death test's "threadsafe" style runs
// this test alone in a new copy of the program.
TEST(VdbFrames, TheOpenVdbModuleIsLoadedOnlyWhenAVdbFileIsRead) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->getAccessor().setValue(openvdb::Coord(1, 2, 3), 1.0f);
  const std::string path = scratch().file("lazy.vdb");
  write_grids(path, {grid});
  EXPECT_EXIT(
      {
        if (io::module_loaded("kcgmm_openvdb")) std::exit(1);
        (void)read_frame(path);
        if (!io::module_loaded("kcgmm_openvdb")) std::exit(2);
        std::exit(read_frame(path).size() == 1 ? 0 : 3);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(VdbFrames, BoolGridActiveTilesExpandToTheirVoxels) {
  auto grid = openvdb::BoolGrid::create(false);
  grid->setName("mask");
  grid->setTransform(openvdb::math::Transform::createLinearTransform(0.5));
  // 16³ fill: stored as an active tile (a whole leaf), plus one more voxel.
  grid->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), true, true);
  grid->tree().setValueOn(openvdb::Coord(-1, 0, 0), true);
  const std::string path = scratch().file("mask.vdb");
  write_grids(path, {grid});
  const PointSet p = read_frame(path);
  EXPECT_EQ(p.size(), 16u * 16u * 16u + 1u);
  EXPECT_EQ(as_set(p).size(), p.size());
  EXPECT_EQ(as_set(p).count({-0.5f, 0.f, 0.f}), 1u);
  EXPECT_EQ(as_set(p).count({7.5f, 7.5f, 7.5f}), 1u);
}

TEST(VdbFrames, LevelSetGivesItsInteriorAndGridIsChosenByName) {
  const float radius = 0.2f, voxel = 0.01f;
  auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, openvdb::Vec3f(0.5f, 0, 0), voxel);
  sphere->setName("body");
  auto other = openvdb::FloatGrid::create(0.0f);
  other->setName("aux");
  other->tree().setValueOn(openvdb::Coord(0), 1.0f);
  auto vectors = openvdb::Vec3SGrid::create();
  vectors->setName("velocity");
  const std::string path = scratch().file("sphere.vdb");
  write_grids(path, {vectors, other, sphere});

  // Without a name: the first float grid in name order, "aux" (one voxel); "body" by name.
  EXPECT_EQ(read_frame(path).size(), 1u);
  FrameReadOptions options;
  options.vdb_grid = "body";
  const PointSet p = read_frame(path, options);
  const double expected = 4.0 / 3.0 * M_PI * std::pow(radius / voxel, 3);  // ≈ 33510 voxels
  EXPECT_NEAR(double(p.size()), expected, 0.03 * expected);
  double cx = 0, max_r = 0;
  for (std::size_t n = 0; n < p.size(); ++n) {
    cx += p.x[n];
    max_r = std::max(max_r, std::hypot(p.x[n] - 0.5, p.y[n], p.z[n]));
  }
  EXPECT_NEAR(cx / double(p.size()), 0.5, 1e-3);
  EXPECT_LT(max_r, radius + voxel);

  options.vdb_grid = "velocity";
  try {
    read_frame(path, options);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("need float, double or bool"), std::string::npos) << e.what();
  }
  options.vdb_grid = "missing";
  try {
    read_frame(path, options);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("no grid named 'missing' (grids: aux (float), body (float), velocity (vec3s))"),
              std::string::npos)
        << e.what();
  }
}

TEST(VdbFrames, MalformedFilesAreInputErrorsNamingTheFile) {
  auto expect_error = [](const std::string& path, const std::string& reason, const FrameReadOptions& options = {}) {
    try {
      read_frame(path, options);
      ADD_FAILURE() << path;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(e.reason().find(reason), std::string::npos) << e.what();
    }
  };
  expect_error(scratch().write("garbage.vdb", std::string(300, 'x')), "not an OpenVDB file");
  expect_error(scratch().write("empty.vdb", ""), "not an OpenVDB file");

  auto vectors = openvdb::Vec3SGrid::create();
  vectors->setName("v");
  write_grids(scratch().file("vectors.vdb"), {vectors});
  expect_error(scratch().file("vectors.vdb"), "no float, double or bool grid (grids: v (vec3s))");

  // A real file cut short.
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(40)), 1.0f, true);
  grid->tree().voxelizeActiveTiles();
  write_grids(scratch().file("full.vdb"), {grid});
  std::ifstream in(scratch().file("full.vdb"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  expect_error(scratch().write("cut.vdb", bytes.substr(0, bytes.size() / 2)), "corrupt or truncated OpenVDB file");

  FrameReadOptions small;
  small.limits.max_voxels = 1000;
  expect_error(scratch().file("full.vdb"), "over the limit of 1000", small);
}

// Byte-mutated files (issue 12: one aborted inside libopenvdb with
// "malloc(): invalid size"): each read gives points or an InputError naming the
// file, and this process carries on (libopenvdb runs in a forked child).
TEST(VdbFrames, ByteMutatedFilesNeverCrashTheReader) {
  auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(8.0f, openvdb::Vec3f(0), 1.0f);
  write_grids(scratch().file("sphere.vdb"), {grid});
  std::ifstream in(scratch().file("sphere.vdb"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t want = read_frame(scratch().file("sphere.vdb")).size();
  ASSERT_GT(want, 1000u);
  std::mt19937 rng(12);
  int errors = 0, read = 0;
  for (int trial = 0; trial < 150; ++trial) {
    std::string mutated = bytes;
    const int flips = 1 + trial % 8;
    for (int f = 0; f < flips; ++f) mutated[rng() % mutated.size()] = char(rng());
    const std::string path = scratch().write("mutated.vdb", mutated);
    try {
      read_frame(path);
      ++read;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      ++errors;
    }
  }
  EXPECT_EQ(errors + read, 150);
  EXPECT_GT(errors, 0);
  // The process is intact: the original still reads the same.
  EXPECT_EQ(read_frame(scratch().file("sphere.vdb")).size(), want);
}

// A 722-byte file found by fuzz_vdb kept libopenvdb's readGrid looping for
// minutes (the caller waited on the child): the child's CPU-time limit ends it.
TEST(VdbFrames, EndlessReadIsStoppedByTheCpuLimit) {
  const std::string path = "fuzz/regressions/vdb/timeout-67bfb3682c2aebbabf47a3be301e6c7dcd5e8d71.vdb";
  EXPECT_EQ(io::vdb_cpu_seconds(0), 10.0);
  EXPECT_EQ(io::vdb_cpu_seconds(std::uintmax_t(100) << 20), 110.0);
  io::vdb_cpu_seconds_override = 1;
  try {
    read_frame(path);
    ADD_FAILURE() << path << " was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
#if defined(__SANITIZE_ADDRESS__)
    // Built with ASan+UBSan (scripts/test.sh --sanitize), libopenvdb's header
    // code in the child is instrumented too, and UBSan stops the child before
    // the loop: RootNode::readTopology loads a byte of this file that is
    // neither 0 nor 1 as a bool. Contained all the same: the child fails, the
    // caller gets an InputError.
    EXPECT_NE(e.reason().find("the OpenVDB reader failed on it"), std::string::npos) << e.what();
#else
    EXPECT_NE(e.reason().find("ran over its CPU-time limit of 1 s"), std::string::npos) << e.what();
#endif
  }
  io::vdb_cpu_seconds_override = 0;
}

}  // namespace
}  // namespace kcgmm
