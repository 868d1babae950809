// PNG reading (issue 12): sizes refused from the header before decoding,
// grey+alpha masks composited (a fully transparent one named), upper-case
// .PNG silhouettes found.
#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <unistd.h>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("kcgmm_png_test_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

void write_grey_alpha(const std::string& path, int width, int height, std::uint8_t grey, std::uint8_t alpha) {
  std::vector<std::uint8_t> pixels(std::size_t(width) * height * 2);
  for (std::size_t n = 0; n < pixels.size(); n += 2) {
    pixels[n] = grey;
    pixels[n + 1] = alpha;
  }
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(width);
  png.height = png_uint_32(height);
  png.format = PNG_FORMAT_GA;
  ASSERT_TRUE(png_image_write_to_file(&png, path.c_str(), 0, pixels.data(), 0, nullptr)) << png.message;
}

void chunk(std::string& out, const char* type, const std::string& data) {
  const auto be32 = [&](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out.push_back(char((v >> s) & 0xff));
  };
  be32(std::uint32_t(data.size()));
  const std::string body = std::string(type, 4) + data;
  out += body;
  be32(std::uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
}

// A valid PNG header declaring width x height grey pixels, with one row of data:
// a 16000x16000 "bomb" of a few hundred bytes.
std::string declared_png(std::uint32_t width, std::uint32_t height) {
  std::string out = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  for (std::uint32_t v : {width, height})
    for (int s = 24; s >= 0; s -= 8) ihdr.push_back(char((v >> s) & 0xff));
  ihdr += std::string("\x08\x00\x00\x00\x00", 5);  // 8-bit grey, deflate, no filter, no interlace
  chunk(out, "IHDR", ihdr);
  std::string row(width + 1, '\0');
  uLongf size = compressBound(uLong(row.size()));
  std::string idat(size, '\0');
  compress(reinterpret_cast<Bytef*>(idat.data()), &size, reinterpret_cast<const Bytef*>(row.data()), uLong(row.size()));
  idat.resize(size);
  chunk(out, "IDAT", idat);
  chunk(out, "IEND", "");
  return out;
}

TEST(Png, HugeDeclaredImageIsRefusedFromItsHeader) {
  TempDir dir;
  const std::string path = (dir.path / "bomb.png").string();
  std::ofstream(path, std::ios::binary) << declared_png(16000, 16000);
  ASSERT_LT(fs::file_size(path), 2000u);
  // RGB: 768 MB decoded, over the 256 MiB default; named before decoding (a
  // decode would fail on the missing rows instead).
  try {
    read_png(path, 3);
    ADD_FAILURE() << "decoded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.reason().find("16000x16000 needs 732 MiB decoded"), std::string::npos) << e.what();
  }
  // A silhouette: the camera's size is checked before decoding.
  ImageLimits camera;
  camera.width = 656;
  camera.height = 490;
  camera.size_from = "camera C1";
  try {
    read_png(path, 1, camera);
    ADD_FAILURE() << "decoded";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("silhouette is 16000x16000 but camera C1 is 656x490"), std::string::npos) << e.what();
  }
}

TEST(Png, GreyAlphaMasksAreCompositedAndFullyTransparentOnesNamed) {
  TempDir dir;
  const std::string opaque = (dir.path / "opaque.png").string();
  write_grey_alpha(opaque, 8, 4, 255, 255);
  const Image mask = read_png(opaque, 1);
  ASSERT_EQ(mask.channels, 1);
  EXPECT_EQ(mask.pixels, std::vector<std::uint8_t>(32, 255));
  const std::string transparent = (dir.path / "transparent.png").string();
  write_grey_alpha(transparent, 8, 4, 255, 0);
  try {
    read_png(transparent, 1);
    ADD_FAILURE() << "a fully transparent mask was read as empty";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), transparent);
    EXPECT_NE(e.reason().find("fully transparent"), std::string::npos) << e.what();
  }
  // As colour (background images) alpha is composited on black as before.
  EXPECT_EQ(read_png(transparent, 3).pixels, std::vector<std::uint8_t>(96, 0));
}

TEST(Png, UpperCaseExtensionSilhouettesAreFound) {
  TempDir dir;
  Camera camera;
  camera.name = "C1";
  camera.width = 4;
  camera.height = 4;
  fs::create_directories(dir.path / "C1");
  write_png((dir.path / "C1" / "000000.PNG").string(), Image(4, 4, 1, 255));
  const auto frames = list_silhouette_frames(dir.path.string(), {camera});
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], "000000.PNG");
  EXPECT_EQ(read_silhouettes(dir.path.string(), {camera}, frames[0]).at(0).pixels, std::vector<std::uint8_t>(16, 255));
}

}  // namespace
}  // namespace kcgmm
