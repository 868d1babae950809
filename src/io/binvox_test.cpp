#include <kcgmm/core/error.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <gtest/gtest.h>

#include "io/test_scratch.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <string>

// Records the largest single allocation so a test can show that a huge declared
// grid is rejected before anything of its size is allocated.
static std::atomic<std::size_t> g_largest_allocation{0};
void* operator new(std::size_t size) {
  std::size_t seen = g_largest_allocation.load();
  while (size > seen && !g_largest_allocation.compare_exchange_weak(seen, size)) {
  }
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

const test::ScratchDir& scratch() {
  static const test::ScratchDir dir("kcgmm_binvox_test");
  return dir;
}
fs::path temp_dir() { return scratch().path(); }
std::string write_file(const std::string& name, const std::string& bytes) { return scratch().write(name, bytes); }

std::string header(const std::string& dim = "dim 2 2 2", const std::string& rest = "translate 0 0 0\nscale 1\n") {
  return "#binvox 1\n" + dim + "\n" + rest + "data\n";
}

std::string runs(std::initializer_list<int> bytes) {
  std::string s;
  for (int b : bytes) s.push_back(char(b));
  return s;
}

VoxelGrid random_grid(std::array<int, 3> dims, double fill, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution occupied(fill);
  VoxelGrid grid;
  grid.dims = dims;
  grid.origin = Vec3(-0.31, 1.25, 0.007);
  grid.voxel_size = 0.0125;
  grid.occupied.resize(std::size_t(dims[0]) * dims[1] * dims[2]);
  for (auto& v : grid.occupied) v = occupied(rng) ? 1 : 0;
  return grid;
}

TEST(Binvox, HandWrittenFileGivesCentresInBinvoxAxisOrder) {
  // dim 2: runs cover voxels in x-major, z, y-fastest order. Linear voxel 1 is
  // (x=0, z=0, y=1); voxel 6 is (x=1, z=1, y=0).
  // scale 4 over 2 voxels: voxel size 2, centre = translate + (idx + 0.5)·2.
  const std::string path = write_file(
      "known.binvox", header("dim 2 2 2", "translate 1 2 3\nscale 4\n") + runs({0, 1, 1, 1, 0, 4, 1, 1, 0, 1}));
  const PointSet points = read_binvox_points(path);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points.voxel_size, 2.0);
  EXPECT_EQ(points.source, path);
  const float expected[2][3] = {{2, 5, 4}, {4, 3, 6}};
  for (int n = 0; n < 2; ++n) {
    EXPECT_EQ(points.x[n], expected[n][0]) << n;
    EXPECT_EQ(points.y[n], expected[n][1]) << n;
    EXPECT_EQ(points.z[n], expected[n][2]) << n;
  }
  const VoxelGrid grid = read_binvox(path);
  EXPECT_EQ(grid.dims, (std::array<int, 3>{2, 2, 2}));
  EXPECT_EQ(grid.occupied[grid.index(0, 1, 0)], 1);
  EXPECT_EQ(grid.occupied[grid.index(1, 0, 1)], 1);
  EXPECT_EQ(std::count(grid.occupied.begin(), grid.occupied.end(), 1), 2);
  EXPECT_EQ(grid.origin, Vec3(1, 2, 3));
}

TEST(Binvox, WriteThenReadRoundTripsNonCubeGridsPaddedToACube) {
  for (unsigned seed = 0; seed < 6; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> dim(1, 23);
    const std::array<int, 3> dims{dim(rng), dim(rng), dim(rng)};
    const VoxelGrid grid = random_grid(dims, seed % 2 ? 0.7 : 0.05, seed);
    const std::string path = (temp_dir() / ("round" + std::to_string(seed) + ".binvox")).string();
    write_binvox(path, grid);
    EXPECT_FALSE(fs::exists(path + ".tmp"));

    const VoxelGrid back = read_binvox(path);
    const int side = std::max({dims[0], dims[1], dims[2]});
    ASSERT_EQ(back.dims, (std::array<int, 3>{side, side, side}));
    EXPECT_EQ(back.origin, grid.origin);
    EXPECT_NEAR(back.voxel_size, grid.voxel_size, 1e-15);
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j)
        for (int k = 0; k < side; ++k) {
          const bool inside = i < dims[0] && j < dims[1] && k < dims[2];
          const int want = inside ? grid.occupied[grid.index(i, j, k)] : 0;
          ASSERT_EQ(back.occupied[back.index(i, j, k)], want) << i << " " << j << " " << k;
        }

    // Centres in metres, computed independently from the original grid.
    const PointSet points = read_binvox_points(path);
    std::size_t n = 0;
    for (int i = 0; i < dims[0]; ++i)
      for (int j = 0; j < dims[1]; ++j)
        for (int k = 0; k < dims[2]; ++k) {
          if (!grid.occupied[grid.index(i, j, k)]) continue;
          ASSERT_LT(n, points.size());
          EXPECT_NEAR(points.x[n], -0.31 + (i + 0.5) * 0.0125, 1e-6);
          EXPECT_NEAR(points.y[n], 1.25 + (j + 0.5) * 0.0125, 1e-6);
          EXPECT_NEAR(points.z[n], 0.007 + (k + 0.5) * 0.0125, 1e-6);
          ++n;
        }
    EXPECT_EQ(n, points.size());
  }
}

TEST(Binvox, PointsStraightFromRunsEqualDenseGridPoints) {
  // Large solid blocks make runs longer than 255 voxels and cross x-slabs.
  VoxelGrid grid = random_grid({37, 37, 37}, 0.3, 42);
  for (int i = 5; i < 30; ++i)
    for (int j = 0; j < 37; ++j)
      for (int k = 10; k < 37; ++k) grid.occupied[grid.index(i, j, k)] = 1;
  const std::string path = (temp_dir() / "blocks.binvox").string();
  write_binvox(path, grid);
  const PointSet direct = read_binvox_points(path);
  const PointSet dense = read_binvox(path).to_points();
  ASSERT_EQ(direct.size(), dense.size());
  EXPECT_GT(direct.size(), 20000u);
  EXPECT_EQ(direct.x, dense.x);
  EXPECT_EQ(direct.y, dense.y);
  EXPECT_EQ(direct.z, dense.z);
  EXPECT_EQ(direct.voxel_size, dense.voxel_size);
}

TEST(Binvox, InMemoryPointsEqualAWriteThenReadBitForBit) {
  // Voxel sizes and sides for which scale / side does not give the voxel size
  // back exactly, origins off the lattice; and an empty grid.
  int unequal = 0;
  const double sizes[] = {0.02, 0.013, 0.1, 0.007};
  for (double size : sizes)
    for (int side : {3, 7, 37, 41}) {
      VoxelGrid grid = random_grid({side, side / 2 + 1, side / 3 + 2}, 0.3, unsigned(side * 1000 * size));
      grid.voxel_size = size;
      grid.origin = Vec3(-1.234567, 0.1 * side, 2.0 / 3.0);
      const std::string path = (temp_dir() / "in_memory.binvox").string();
      write_binvox(path, grid);
      const PointSet read = read_binvox_points(path), memory = binvox_points(grid, path);
      ASSERT_EQ(read.size(), memory.size());
      EXPECT_EQ(read.x, memory.x);
      EXPECT_EQ(read.y, memory.y);
      EXPECT_EQ(read.z, memory.z);
      EXPECT_EQ(read.voxel_size, memory.voxel_size);
      EXPECT_EQ(memory.source, path);
      unequal += read.voxel_size != size;
    }
  EXPECT_GT(unequal, 0) << "no case where the file's voxel size differs from the grid's: the test shows nothing";
  VoxelGrid empty;
  empty.dims = {1, 1, 1};
  empty.voxel_size = 0.02;
  empty.occupied.assign(1, 0);
  EXPECT_TRUE(binvox_points(empty).empty());
}

TEST(Binvox, EmptyGridGivesNoPoints) {
  VoxelGrid grid;
  grid.dims = {3, 4, 5};
  grid.voxel_size = 0.01;
  grid.occupied.assign(60, 0);
  const std::string path = (temp_dir() / "empty.binvox").string();
  write_binvox(path, grid);
  EXPECT_TRUE(read_binvox_points(path).empty());
}

TEST(VoxelGrid, CroppedToOccupiedKeepsEveryCentreOnASmallerGrid) {
  VoxelGrid grid;
  grid.dims = {40, 30, 20};
  grid.voxel_size = 0.02;
  grid.origin = Vec3(-1.0, 2.0, -0.5);
  grid.occupied.assign(40 * 30 * 20, 0);
  const std::array<std::array<int, 3>, 4> on{{{3, 7, 19}, {25, 7, 2}, {10, 29, 5}, {12, 12, 12}}};
  for (const auto& v : on) grid.occupied[grid.index(v[0], v[1], v[2])] = 1;
  const VoxelGrid crop = cropped_to_occupied(grid);
  EXPECT_EQ(crop.dims, (std::array<int, 3>{25 - 3 + 1, 29 - 7 + 1, 19 - 2 + 1}));
  EXPECT_EQ(crop.voxel_size, grid.voxel_size);
  const PointSet a = grid.to_points(), b = crop.to_points();
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  // Both in the same (x-major) order: the same centres.
  for (std::size_t n = 0; n < a.size(); ++n) {
    EXPECT_NEAR(a.x[n], b.x[n], 1e-6);
    EXPECT_NEAR(a.y[n], b.y[n], 1e-6);
    EXPECT_NEAR(a.z[n], b.z[n], 1e-6);
  }
  grid.occupied.assign(grid.occupied.size(), 0);
  const VoxelGrid empty = cropped_to_occupied(grid);
  EXPECT_EQ(empty.dims, (std::array<int, 3>{1, 1, 1}));
  EXPECT_TRUE(empty.to_points().empty());
}

struct BadCase {
  const char* name;
  std::string bytes;
  const char* reason;  // a substring of the expected message
};

TEST(Binvox, MalformedFilesAreRejectedNamingTheFileAndTheProblem) {
  const std::string ok_rest = "translate 0 0 0\nscale 1\n";
  const std::vector<BadCase> cases = {
      {"empty", "", "empty file"},
      {"magic", "#binvax 1\ndim 2 2 2\n" + ok_rest + "data\n" + runs({0, 8}), "not a binvox file"},
      {"version", "#binvox 2\ndim 2 2 2\n" + ok_rest + "data\n" + runs({0, 8}), "unsupported binvox version 2"},
      {"version_missing", "#binvox\ndim 2 2 2\n" + ok_rest + "data\n" + runs({0, 8}), "malformed version"},
      {"no_dim", "#binvox 1\n" + ok_rest + "data\n" + runs({0, 8}), "no 'dim' line"},
      {"no_translate", "#binvox 1\ndim 2 2 2\nscale 1\ndata\n" + runs({0, 8}), "no 'translate' line"},
      {"no_scale", "#binvox 1\ndim 2 2 2\ntranslate 0 0 0\ndata\n" + runs({0, 8}), "no 'scale' line"},
      {"dim_two_numbers", header("dim 2 2") + runs({0, 8}), "malformed 'dim'"},
      {"dim_text", header("dim 2 x 2") + runs({0, 8}), "malformed 'dim'"},
      {"dim_zero", header("dim 2 0 2") + runs({0, 8}), "must be positive"},
      {"dim_negative", header("dim -2 2 2") + runs({0, 8}), "must be positive"},
      {"dim_too_big_for_int64", header("dim 99999999999999999999 1 1") + runs({0, 8}), "malformed 'dim'"},
      {"dim_over_limit", header("dim 2000 2000 2000") + runs({0, 8}), "exceeds the limit"},
      {"dim_product_overflows", header("dim 4294967296 4294967296 4294967296") + runs({0, 8}), "exceeds the limit"},
      {"scale_nan", header("dim 2 2 2", "translate 0 0 0\nscale nan\n") + runs({0, 8}), "finite and positive"},
      {"scale_zero", header("dim 2 2 2", "translate 0 0 0\nscale 0\n") + runs({0, 8}), "finite and positive"},
      {"scale_negative", header("dim 2 2 2", "translate 0 0 0\nscale -1\n") + runs({0, 8}), "finite and positive"},
      {"scale_text", header("dim 2 2 2", "translate 0 0 0\nscale big\n") + runs({0, 8}), "malformed 'scale'"},
      {"translate_inf", header("dim 2 2 2", "translate 0 inf 0\nscale 1\n") + runs({0, 8}), "must be finite"},
      {"translate_short", header("dim 2 2 2", "translate 0 0\nscale 1\n") + runs({0, 8}), "malformed 'translate'"},
      {"duplicate_dim", header("dim 2 2 2\ndim 2 2 2") + runs({0, 8}), "duplicate 'dim'"},
      {"unknown_line", header("dim 2 2 2\ncolour red") + runs({0, 8}), "unknown header line"},
      {"no_data_line", "#binvox 1\ndim 2 2 2\n" + ok_rest, "without a 'data' line"},
      {"no_data", header(), "no voxel data"},
      {"truncated_runs", header() + runs({0, 4, 1, 2}), "covers only 6 of 8"},
      {"truncated_pair", header() + runs({0, 4, 1, 2, 0}), "inside a (value, count) pair"},
      {"run_overflows", header() + runs({0, 4, 1, 5}), "overflow the grid"},
      {"count_zero", header() + runs({0, 0, 0, 8}), "count 0"},
      {"value_two", header() + runs({2, 8}), "value 2"},
      {"extra_bytes", header() + runs({0, 8, 1, 1}), "extra data"},
      {"huge_dim_tiny_data", header("dim 1024 1024 1024") + runs({0, 255, 0, 255}), "truncated"},
      {"binary_garbage", std::string(5000, '\x01'), "header line longer"},
  };
  for (const BadCase& c : cases) {
    const std::string path = write_file(std::string(c.name) + ".binvox", c.bytes);
    for (int reader = 0; reader < 2; ++reader) {
      try {
        if (reader == 0) read_binvox(path);
        else read_binvox_points(path);
        ADD_FAILURE() << c.name << ": accepted";
      } catch (const InputError& e) {
        EXPECT_EQ(e.file(), path) << c.name;
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << c.name << ": " << e.what();
        EXPECT_NE(e.reason().find(c.reason), std::string::npos) << c.name << ": " << e.what();
      }
    }
  }
}

TEST(Binvox, HugeDeclaredGridIsRejectedWithoutAllocatingIt) {
  // 1024³ = 1 G voxels is under the default limit, but 4 bytes of data cannot
  // cover it: the reader must say so before allocating the 1 GiB grid.
  const std::string path = write_file("huge.binvox", header("dim 1024 1024 1024") + runs({1, 255, 1, 255}));
  g_largest_allocation = 0;
  EXPECT_THROW(read_binvox(path), InputError);
  EXPECT_THROW(read_binvox_points(path), InputError);
  EXPECT_LT(g_largest_allocation.load(), std::size_t(1) << 20);
  // A tighter limit rejects a grid the default accepts.
  const std::string small = write_file("limit.binvox", header("dim 4 4 4") + runs({0, 64}));
  EXPECT_NO_THROW(read_binvox(small));
  GridLimits limits;
  limits.max_voxels = 63;
  try {
    read_binvox(small, limits);
    ADD_FAILURE() << "accepted 64 voxels over a limit of 63";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("exceeds the limit of 63"), std::string::npos) << e.what();
  }
}

// Run-length bombs (issue 12): a few MB of (value, 255) pairs describe a full
// 1024³ grid (13 GB of points) or an empty 1×46340×46340 one (a 2 GB slab).
std::string repeated_runs(int value, std::uint64_t voxels) {
  std::string s;
  s.reserve(std::size_t(2 * (voxels / 255 + 1)));
  for (; voxels >= 255; voxels -= 255) s += {char(value), char(255)};
  if (voxels) s += {char(value), char(voxels)};
  return s;
}

void expect_budget_error(const std::string& path, const GridLimits& limits) {
  g_largest_allocation = 0;
  try {
    read_binvox_points(path, limits);
    ADD_FAILURE() << path << ": read over the memory budget";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.reason().find("over the memory budget"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("--max-memory"), std::string::npos) << e.what();
  }
  EXPECT_LT(g_largest_allocation.load(), std::size_t(4) << 20) << "allocated before checking the budget";
}

TEST(Binvox, FullGridBombIsRefusedByTheMemoryBudgetBeforeAllocating) {
  const std::string path =
      write_file("full1024.binvox", header("dim 1024 1024 1024") + repeated_runs(1, 1024ull * 1024 * 1024));
  expect_budget_error(path, GridLimits{});
  // The same grid of 100³ fits the default budget and not a 1 MiB one.
  const std::string small = write_file("full100.binvox", header("dim 100 100 100") + repeated_runs(1, 1000000));
  EXPECT_EQ(read_binvox_points(small).size(), 1000000u);
  GridLimits tight;
  tight.max_bytes = std::size_t(1) << 20;
  expect_budget_error(small, tight);
  // The dense grid (read_binvox): 10^6 bytes, over a budget of 512 KiB.
  GridLimits dense;
  dense.max_bytes = std::size_t(512) << 10;
  EXPECT_THROW(read_binvox(small, dense), InputError);
}

TEST(Binvox, HugeEmptySlabBombIsRefusedBeforeAllocating) {
  // An empty grid 1 x 4000 x 4000: a 16 MB slab, over a budget of 8 MiB.
  const std::string path = write_file("slab.binvox", header("dim 1 4000 4000") + repeated_runs(0, 16000000));
  GridLimits limits;
  limits.max_bytes = std::size_t(8) << 20;
  expect_budget_error(path, limits);
  limits.max_bytes = std::size_t(64) << 20;
  EXPECT_EQ(read_binvox_points(path, limits).size(), 0u);
}

TEST(Binvox, MissingFileIsAnInputErrorNamingIt) {
  const std::string path = (temp_dir() / "does_not_exist.binvox").string();
  try {
    read_binvox_points(path);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
  }
}

TEST(Binvox, FailedWriteLeavesNoFile) {
  VoxelGrid grid = random_grid({2, 2, 2}, 0.5, 1);
  const std::string path = (temp_dir() / "no_such_dir" / "out.binvox").string();
  EXPECT_THROW(write_binvox(path, grid), InputError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  grid.voxel_size = 0;
  const std::string bad = (temp_dir() / "bad_grid.binvox").string();
  EXPECT_THROW(write_binvox(bad, grid), InputError);
  EXPECT_FALSE(fs::exists(bad));
}

TEST(Binvox, WindowsLineEndsInTheHeaderAreAccepted) {
  const std::string path =
      write_file("crlf.binvox", "#binvox 1\r\ndim 1 1 1\r\ntranslate 0 0 0\r\nscale 0.5\r\ndata\r\n" + runs({1, 1}));
  const PointSet p = read_binvox_points(path);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_FLOAT_EQ(p.x[0], 0.25f);
}

}  // namespace
}  // namespace kcgmm
