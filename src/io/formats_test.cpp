// .npy, .ply, .xyz and .csv frames: known content and malformed files.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <gtest/gtest.h>

#include "io/test_scratch.hpp"

#include <chrono>
#include <cstring>
#include <random>

namespace kcgmm {
namespace {

const test::ScratchDir& scratch() {
  static const test::ScratchDir dir("kcgmm_formats_test");
  return dir;
}

// An .npy file exactly as numpy.save writes it (format 1.0, header padded to 64).
std::string npy(const std::string& descr, bool fortran, const std::string& shape, const std::string& data) {
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape + ", }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += char(1);
  out += char(0);
  out += char(header.size() & 0xff);
  out += char(header.size() >> 8);
  return out + header + data;
}

template <class T>
std::string bytes_of(const std::vector<T>& values, bool big_endian = false) {
  std::string s(values.size() * sizeof(T), '\0');
  std::memcpy(s.data(), values.data(), s.size());
  if (big_endian)
    for (std::size_t i = 0; i < values.size(); ++i)
      std::reverse(s.begin() + i * sizeof(T), s.begin() + (i + 1) * sizeof(T));
  return s;
}

void expect_error(const std::string& path, const std::string& reason, const FrameReadOptions& options = {}) {
  try {
    read_frame(path, options);
    ADD_FAILURE() << path << " accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find(reason), std::string::npos) << "want '" << reason << "', got: " << e.what();
  }
}

void expect_points(const PointSet& p, const std::vector<std::array<float, 3>>& want) {
  ASSERT_EQ(p.size(), want.size());
  for (std::size_t n = 0; n < want.size(); ++n) {
    EXPECT_EQ(p.x[n], want[n][0]) << n;
    EXPECT_EQ(p.y[n], want[n][1]) << n;
    EXPECT_EQ(p.z[n], want[n][2]) << n;
  }
}

VoxelGrid random_grid(std::array<int, 3> dims, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(0.3);
  VoxelGrid g;
  g.dims = dims;
  g.voxel_size = 0.02;
  g.origin = Vec3(1.0, -2.0, 0.5);
  g.occupied.resize(std::size_t(dims[0]) * dims[1] * dims[2]);
  for (auto& v : g.occupied) v = on(rng);
  return g;
}

// The grid's bytes in C order (index (i·ny + j)·nz + k) or Fortran order
// (i + nx·(j + ny·k)), with occupied cells set to `on`.
std::string grid_bytes(const VoxelGrid& g, bool fortran, char on = 1) {
  const auto [nx, ny, nz] = g.dims;
  std::string s(g.occupied.size(), '\0');
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k)
        if (g.occupied[g.index(i, j, k)]) s[fortran ? std::size_t(i + nx * (j + ny * k)) : g.index(i, j, k)] = on;
  return s;
}

// --- .npy --------------------------------------------------------------------

TEST(NpyFrames, OccupancyGridWithSidecarGivesVoxelCentres) {
  const VoxelGrid g = random_grid({3, 4, 5}, 1);
  const std::string path = scratch().write("grid_c.npy", npy("|b1", false, "(3, 4, 5)", grid_bytes(g, false)));
  scratch().write("grid_c.json", R"({"voxel_size": 0.02, "origin": [1.0, -2.0, 0.5]})");
  const PointSet p = read_frame(path);
  const PointSet want = g.to_points();
  EXPECT_EQ(p.x, want.x);
  EXPECT_EQ(p.y, want.y);
  EXPECT_EQ(p.z, want.z);
  EXPECT_EQ(p.voxel_size, 0.02);
  EXPECT_EQ(p.source, path);
  // One centre by hand: the first occupied voxel in C order.
  for (int n = 0; n < 60; ++n)
    if (g.occupied[n]) {
      const int i = n / 20, j = (n / 5) % 4, k = n % 5;
      EXPECT_FLOAT_EQ(p.x[0], float(1.0 + 0.02 * (i + 0.5)));
      EXPECT_FLOAT_EQ(p.y[0], float(-2.0 + 0.02 * (j + 0.5)));
      EXPECT_FLOAT_EQ(p.z[0], float(0.5 + 0.02 * (k + 0.5)));
      break;
    }
}

TEST(NpyFrames, FortranOrderAndUint8GridsGiveTheSamePoints) {
  const VoxelGrid g = random_grid({6, 3, 4}, 2);
  const std::string sidecar = R"({"voxel_size": 0.02, "origin": [1.0, -2.0, 0.5]})";
  const std::string c = scratch().write("g6c.npy", npy("|b1", false, "(6, 3, 4)", grid_bytes(g, false)));
  scratch().write("g6c.json", sidecar);
  const std::string f = scratch().write("g6f.npy", npy("|b1", true, "(6, 3, 4)", grid_bytes(g, true)));
  scratch().write("g6f.json", sidecar);
  const std::string u = scratch().write("g6u.npy", npy("|u1", false, "(6, 3, 4)", grid_bytes(g, false, char(255))));
  scratch().write("g6u.json", sidecar);
  const PointSet pc = read_frame(c), pf = read_frame(f), pu = read_frame(u);
  EXPECT_EQ(pc.size(), std::size_t(std::count(g.occupied.begin(), g.occupied.end(), 1)));
  EXPECT_EQ(pf.x, pc.x);
  EXPECT_EQ(pf.y, pc.y);
  EXPECT_EQ(pf.z, pc.z);
  EXPECT_EQ(pu.x, pc.x);
  EXPECT_EQ(pu.z, pc.z);
}

TEST(NpyFrames, OptionsOverrideTheSidecarAndOriginDefaultsToZero) {
  VoxelGrid g;
  g.dims = {2, 1, 1};
  g.occupied = {0, 1};
  const std::string path = scratch().write("over.npy", npy("|b1", false, "(2, 1, 1)", grid_bytes(g, false)));
  scratch().write("over.json", R"({"voxel_size": 0.5})");
  expect_points(read_frame(path), {{0.75f, 0.25f, 0.25f}});
  FrameReadOptions options;
  options.voxel_size = 0.1;
  options.origin = Vec3(10, 20, 30);
  expect_points(read_frame(path, options), {{10.15f, 20.05f, 30.05f}});
}

TEST(NpyFrames, PointArraysInFloat32Float64COrFortranOrderAndBigEndian) {
  const std::vector<float> f32 = {0.1f, 0.2f, 0.3f, -1.5f, 2.25f, 1e-3f};
  const std::vector<double> f64 = {0.1, 0.2, 0.3, -1.5, 2.25, 1e-3};
  const std::vector<std::array<float, 3>> want = {{0.1f, 0.2f, 0.3f}, {-1.5f, 2.25f, 1e-3f}};
  expect_points(read_frame(scratch().write("p32.npy", npy("<f4", false, "(2, 3)", bytes_of(f32)))), want);
  expect_points(read_frame(scratch().write("p64.npy", npy("<f8", false, "(2, 3)", bytes_of(f64)))), want);
  expect_points(read_frame(scratch().write("p64be.npy", npy(">f8", false, "(2, 3)", bytes_of(f64, true)))), want);
  // Fortran order: the columns one after the other.
  const std::vector<double> columns = {0.1, -1.5, 0.2, 2.25, 0.3, 1e-3};
  expect_points(read_frame(scratch().write("p64f.npy", npy("<f8", true, "(2, 3)", bytes_of(columns)))), want);
  EXPECT_TRUE(read_frame(scratch().write("p0.npy", npy("<f4", false, "(0, 3)", ""))).empty());
  // Point arrays need no sidecar; a given voxel size is recorded.
  FrameReadOptions options;
  options.voxel_size = 0.01;
  EXPECT_EQ(read_frame(scratch().file("p32.npy"), options).voxel_size, 0.01);
}

TEST(NpyFrames, MalformedFilesAreRejectedNamingTheFile) {
  const std::string grid8 = std::string(8, '\1');
  const auto& d = scratch();
  d.write("nogeom.json", "{}");
  expect_error(d.write("magic.npy", "\x93NUMPZ" + std::string(200, ' ')), "not a NumPy .npy file");
  expect_error(d.write("version.npy", std::string("\x93NUMPY\x09\x00", 8) + std::string(200, ' ')), "format version 9");
  expect_error(d.write("short.npy", std::string("\x93NUMPY\x01\x00\xff\x00{", 11)), "truncated .npy header");
  expect_error(d.write("trunc.npy", npy("<f4", false, "(2, 3)", std::string(20, '\0'))), "truncated");
  expect_error(d.write("extra.npy", npy("<f4", false, "(2, 3)", std::string(28, '\0'))), "4 bytes after the end");
  expect_error(d.write("int.npy", npy("<i4", false, "(2, 3)", std::string(24, '\0'))), "unsupported .npy dtype '<i4'");
  expect_error(d.write("oned.npy", npy("<f4", false, "(6,)", std::string(24, '\0'))), "unsupported .npy shape (6,)");
  expect_error(d.write("n4.npy", npy("<f4", false, "(2, 4)", std::string(32, '\0'))), "unsupported .npy shape (2, 4)");
  expect_error(d.write("f3d.npy", npy("<f4", false, "(2, 2, 2)", std::string(32, '\0'))), "not float");
  expect_error(d.write("b2d.npy", npy("|b1", false, "(2, 3)", std::string(6, '\1'))), "must be float32 or float64");
  expect_error(d.write("noshape.npy", npy("<f4", false, "(2, 3)", "").replace(50, 5, "shapX")),
               "malformed .npy header");
  expect_error(d.write("huge.npy", npy("|b1", false, "(100000, 100000, 100000)", grid8)), "truncated");
  expect_error(d.write("nan.npy", npy("<f8", false, "(1, 3)", bytes_of(std::vector<double>{0, NAN, 0}))),
               "point 0 is not finite");
  expect_error(d.write("nogeom.npy", npy("|b1", false, "(2, 2, 2)", grid8)), "needs its voxel size");
  expect_error(d.write("nosidecar.npy", npy("|b1", false, "(2, 2, 2)", grid8)), "nosidecar.json");
  d.write("badside.npy", npy("|b1", false, "(2, 2, 2)", grid8));
  d.write("badside.json", R"({"voxel_size": -1})");
  try {
    read_frame(d.file("badside.npy"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), d.file("badside.json"));
  }
  FrameReadOptions small;
  small.voxel_size = 1;
  small.limits.max_voxels = 7;
  expect_error(d.write("limit.npy", npy("|b1", false, "(2, 2, 2)", grid8)), "exceeds the limit of 7", small);
}

// --- .ply --------------------------------------------------------------------

TEST(PlyFrames, AsciiVerticesWithOtherPropertiesAndFaces) {
  const std::string path = scratch().write("a.ply",
                                           "ply\nformat ascii 1.0\ncomment made by hand\n"
                                           "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                           "property uchar red\nproperty list uchar int idx\n"
                                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                           "0.5 1.5 -2 255 2 7 8\n1e-3 0 0 0 0\n\n3 4 5 1 1 9\n3 0 1 2\n");
  expect_points(read_frame(path), {{0.5f, 1.5f, -2.f}, {1e-3f, 0, 0}, {3, 4, 5}});
}

template <class T>
void append(std::string& s, T v, bool big = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  if (big) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

TEST(PlyFrames, BinaryLittleAndBigEndianWithDoublesAndElementsBeforeVertex) {
  for (bool big : {false, true}) {
    std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement camera 1\nproperty list uchar float params\n"
                    "element vertex 2\nproperty double x\nproperty uchar flag\nproperty double y\nproperty float z\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    append<std::uint8_t>(s, 2);
    append<float>(s, 1.f, big);
    append<float>(s, 2.f, big);
    for (int v = 0; v < 2; ++v) {
      append<double>(s, 0.125 + v, big);
      append<std::uint8_t>(s, 9);
      append<double>(s, -3.0 * v, big);
      append<float>(s, 0.5f, big);
    }
    append<std::uint8_t>(s, 3);
    for (int i : {0, 1, 0}) append<std::int32_t>(s, i, big);
    const std::string path = scratch().write(big ? "be.ply" : "le.ply", s);
    expect_points(read_frame(path), {{0.125f, 0.f, 0.5f}, {1.125f, -3.f, 0.5f}});
  }
}

// fuzz_ply: an element without properties declared with 10^16 rows before the
// vertices kept the binary reader skipping empty rows for ever.
TEST(PlyFrames, ElementWithoutPropertiesBeforeTheVerticesTakesNoBytes) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement nothing 10000000000000000\nelement vertex 1\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n";
  for (float c : {0.25f, -1.f, 2.f}) append<float>(s, c);
  const auto start = std::chrono::steady_clock::now();
  expect_points(read_frame(scratch().write("empty_element.ply", s)), {{0.25f, -1.f, 2.f}});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  // ASCII the same: such rows have no tokens, so no line is skipped for them.
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement nothing 10000000000000000\nelement vertex 1\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n0.25 -1 2\n";
  expect_points(read_frame(scratch().write("empty_element_ascii.ply", ascii)), {{0.25f, -1.f, 2.f}});
}

TEST(PlyFrames, FastAndListPathsAgreeOnAThousandFloatVertices) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1, 1);
  std::string fixed =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  std::string listed =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\n"
      "property float z\nproperty list uchar float extra\nend_header\n";
  std::vector<std::array<float, 3>> want;
  for (int v = 0; v < 1000; ++v) {
    want.push_back({u(rng), u(rng), u(rng)});
    for (float c : want.back()) append<float>(fixed, c), append<float>(listed, c);
    append<std::uint8_t>(listed, 1);
    append<float>(listed, 7.f);
  }
  expect_points(read_frame(scratch().write("fixed.ply", fixed)), want);
  expect_points(read_frame(scratch().write("listed.ply", listed)), want);
}

TEST(PlyFrames, MalformedFilesAreRejectedNamingTheFile) {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const auto& d = scratch();
  expect_error(d.write("notply.ply", "obj\n"), "not a PLY file");
  expect_error(d.write("noformat.ply", "ply\nelement vertex 1\n" + xyz + "end_header\n1 2 3\n"), "no format line");
  expect_error(d.write("fmt.ply", "ply\nformat binary_middle_endian 1.0\n"), "unknown PLY format");
  expect_error(d.write("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz), "without 'end_header'");
  expect_error(d.write("novertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n"), "no 'element vertex'");
  expect_error(
      d.write("noz.ply",
              "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n"),
      "no property 'z'");
  expect_error(d.write("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\nend_header\n"),
               "unknown property type 'real'");
  expect_error(d.write("count.ply", "ply\nformat ascii 1.0\nelement vertex -4\n" + xyz + "end_header\n"),
               "malformed element line");
  expect_error(d.write("text.ply", "ply\nformat ascii 1.0\nelement vertex 2\n" + xyz + "end_header\n1 2 3\n1 two 3\n"),
               "'two' is not a number");
  expect_error(d.write("fewascii.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + xyz + "end_header\n1 2 3\n"),
               "truncated");
  expect_error(d.write("shortrow.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "end_header\n1 2\n"),
               "too few values");
  // 10⁹ vertices declared, 12 bytes present: rejected before reserving.
  expect_error(d.write("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n" + xyz +
                                       "end_header\n" + std::string(12, '\0')),
               "truncated");
  expect_error(d.write("nan.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "end_header\n1 nan 3\n"),
               "not finite");
}

// --- .xyz / .csv ------------------------------------------------------------------

TEST(TextFrames, XyzWithCommentsBlankLinesAndExtraColumns) {
  const std::string path =
      scratch().write("p.xyz", "# scanner export\n\n0.1 0.2 0.3\n  -1\t2e-2   3  0.9 # intensity\n\n");
  expect_points(read_frame(path), {{0.1f, 0.2f, 0.3f}, {-1.f, 0.02f, 3.f}});
}

TEST(TextFrames, CsvHeaderSelectsColumnsByName) {
  const std::string named = scratch().write("named.csv", "id,Z,X,intensity,Y\n7,3,1,0.5,2\r\n8, 6, 4, 0.5, 5\n");
  expect_points(read_frame(named), {{1, 2, 3}, {4, 5, 6}});
  const std::string plain = scratch().write("plain.csv", "a,b,c\n1,2,3\n");
  expect_points(read_frame(plain), {{1, 2, 3}});
  const std::string bare = scratch().write("bare.CSV", "1.5,2.5,3.5\n");
  expect_points(read_frame(bare), {{1.5f, 2.5f, 3.5f}});
}

TEST(TextFrames, MalformedLinesAreRejectedWithTheLineNumber) {
  struct Case {
    const char* name;
    const char* text;
    const char* reason;
    int line;
  };
  const Case cases[] = {
      {"few.xyz", "1 2 3\n# c\n4 5\n", "expected at least 3 values", 3},
      {"word.csv", "x,y,z\n1,2,3\n1,b,3\n", "y value 'b' is not a number", 3},
      {"empty.csv", "1,,3\n", "empty y value", 1},
      {"nan.xyz", "1 2 3\nnan 1 1\n", "not finite", 2},
      {"named.csv", "x,y,z,w\n1,2\n", "expected at least 3 values", 2},
  };
  for (const Case& c : cases) {
    const std::string path = scratch().write(c.name, c.text);
    try {
      read_frame(path);
      ADD_FAILURE() << c.name;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
    }
  }
}

// The memory budget (issue 12): every reader refuses a frame whose points (or
// grid) would need more than FrameReadOptions.limits.max_bytes, naming the file
// and the flag that raises it.
TEST(MemoryBudget, EveryPointReaderRefusesAFrameOverTheBudget) {
  FrameReadOptions tight;
  tight.limits.max_bytes = 1200;  // 100 points of 12 bytes
  const std::string why = "over the memory budget";
  // .npy N×3 float32: 200 points.
  const std::string points =
      scratch().write("budget_points.npy", npy("<f4", false, "(200, 3)", bytes_of(std::vector<float>(600, 0.5f))));
  expect_error(points, why, tight);
  EXPECT_EQ(read_frame(points).size(), 200u);
  // .npy occupancy grid 10×10×10, all occupied: 1000 points.
  const std::string grid =
      scratch().write("budget_grid.npy", npy("|u1", false, "(10, 10, 10)", std::string(1000, '\1')));
  tight.voxel_size = 0.01;
  expect_error(grid, why, tight);
  FrameReadOptions loose;
  loose.voxel_size = 0.01;
  EXPECT_EQ(read_frame(grid, loose).size(), 1000u);
  tight.voxel_size = 0;
  // .ply binary: 200 vertices declared, checked from the header.
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 200\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  ply += bytes_of(std::vector<float>(600, 0.25f));
  expect_error(scratch().write("budget.ply", ply), why, tight);
  // .xyz: 200 lines.
  std::string xyz;
  for (int n = 0; n < 200; ++n) xyz += std::to_string(n) + " 0 0\n";
  const std::string text = scratch().write("budget.xyz", xyz);
  expect_error(text, why, tight);
  try {
    read_frame(text, tight);
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("--max-memory"), std::string::npos) << e.what();
  }
}

TEST(TextFrames, AHugeTokenIsNotEchoedWhole) {
  const std::string path = scratch().write("long_token.xyz", "1 2 " + std::string(1 << 20, '7') + "x\n");
  try {
    read_frame(path);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_LT(std::string(e.what()).size(), 300u) << "message of " << std::string(e.what()).size() << " bytes";
    EXPECT_NE(e.reason().find("1048577 bytes"), std::string::npos) << e.what();
  }
}

TEST(MixedFrames, DirectoryOfMixedFormatsIgnoresSidecars) {
  test::ScratchDir dir("kcgmm_formats_mixed");
  dir.write("f1.xyz", "0 0 0\n");
  dir.write("f2.csv", "1,1,1\n2,2,2\n");
  dir.write("f3.npy", npy("<f4", false, "(3, 3)", std::string(36, '\0')));
  dir.write("f3.json", R"({"voxel_size": 0.1})");
  const auto frames = open_frames(dir.path().string());
  ASSERT_EQ(frames->size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(frames->load(i).size(), i + 1);
}

}  // namespace
}  // namespace kcgmm
