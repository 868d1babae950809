// Video in: H.264 clips written by VideoWriter read back by VideoReader, and the
// footage of several cameras (PNG folders, videos, offsets, camera map, frame
// counts) with its errors.
#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/carve/video.hpp>
#include <kcgmm/core/error.hpp>

#include "io/module_loader.hpp"
#include "io/test_scratch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

// A smooth pattern that moves with the frame index (H.264 keeps it well).
Image pattern(int width, int height, int frame) {
  Image image(width, height, 3);
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col) {
      image.at(col, row, 0) = static_cast<std::uint8_t>((col * 255) / width);
      image.at(col, row, 1) = static_cast<std::uint8_t>((row * 255) / height);
      image.at(col, row, 2) = static_cast<std::uint8_t>(std::abs(col - 8 * frame) < 10 ? 230 : 40);
    }
  return image;
}

void write_clip(const std::string& path, int frames, int width = 96, int height = 64) {
  VideoWriter writer(path, width, height);
  for (int k = 0; k < frames; ++k) writer.write(pattern(width, height, k));
  writer.close();
}

double mean_abs_difference(const Image& a, const Image& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) sum += std::abs(int(a.pixels[i]) - int(b.pixels[i]));
  return sum / static_cast<double>(a.pixels.size());
}

// True when a shared library whose file name contains `name` is mapped in this process.
bool mapped(const std::string& name) {
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);)
    if (line.find(name) != std::string::npos) return true;
  return false;
}

// FFmpeg is a module (io/module_loader.hpp): a program linked with kcgmm maps
// none of its libraries until it opens a video. In a fresh process (the death
// test's "threadsafe" style runs this test alone in a new copy of the program),
// since the other tests here load it.
TEST(Video, FfmpegIsLoadedOnlyWhenAVideoIsOpened) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  test::ScratchDir dir("kcgmm_video_lazy");
  const std::string path = dir.file("clip.mp4");
  EXPECT_EXIT(
      {
        if (mapped("libavformat") || mapped("libavcodec") || io::module_loaded("kcgmm_ffmpeg")) std::exit(1);
        write_clip(path, 2);
        if (!mapped("libavformat") || !io::module_loaded("kcgmm_ffmpeg")) std::exit(2);
        if (VideoReader(path).info().frames != 2) std::exit(3);
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(Video, H264ClipReadsBackFrameByFrameCloseToTheFramesEncoded) {
  test::ScratchDir dir("kcgmm_video_roundtrip");
  const std::string path = dir.file("clip.mp4");
  write_clip(path, 10);
  VideoReader reader(path, "C1");
  EXPECT_EQ(reader.info().frames, 10);
  EXPECT_EQ(reader.info().width, 96);
  EXPECT_EQ(reader.info().height, 64);
  EXPECT_EQ(reader.info().codec, "h264");
  EXPECT_NEAR(reader.info().fps, 30.0, 1e-6);
  Image frame;
  int k = 0;
  while (reader.read(frame)) {
    ASSERT_EQ(frame.channels, 3);
    // Lossy, but each frame is its own pattern (the moving bar), not a neighbour's.
    const double own = mean_abs_difference(frame, pattern(96, 64, k));
    EXPECT_LT(own, 6.0) << "frame " << k;
    if (k > 0) {
      EXPECT_LT(own, mean_abs_difference(frame, pattern(96, 64, k - 1))) << "frame " << k;
    }
    ++k;
  }
  EXPECT_EQ(k, 10);
  EXPECT_FALSE(reader.read(frame));
}

TEST(Video, AviContainerAndSkipping) {
  test::ScratchDir dir("kcgmm_video_avi");
  const std::string path = dir.file("clip.avi");
  write_clip(path, 6);
  VideoReader reader(path);
  EXPECT_EQ(reader.info().frames, 6);
  ASSERT_TRUE(reader.skip(4));
  Image frame;
  ASSERT_TRUE(reader.read(frame));
  EXPECT_LT(mean_abs_difference(frame, pattern(96, 64, 4)), mean_abs_difference(frame, pattern(96, 64, 3)));
  EXPECT_EQ(reader.position(), 5);
  EXPECT_FALSE(reader.skip(2));
}

TEST(Video, UndecodableAndMissingFilesNameTheFileAndTheCamera) {
  test::ScratchDir dir("kcgmm_video_bad");
  const std::string garbage = dir.write("cam02.mp4", std::string(4096, 'x'));
  std::string message = test::input_error([&] { VideoReader reader(garbage, "cam02"); });
  EXPECT_NE(message.find(garbage), std::string::npos) << message;
  EXPECT_NE(message.find("camera cam02"), std::string::npos) << message;
  message = test::input_error([&] { VideoReader reader(dir.file("none.mp4"), "cam09"); });
  EXPECT_NE(message.find("none.mp4"), std::string::npos) << message;
  EXPECT_NE(message.find("camera cam09"), std::string::npos) << message;
  // Through find_footage: the broken camera is named, not the first one.
  write_clip(dir.file("cam01.mp4"), 4);
  message = test::input_error([&] { find_footage(dir.path().string(), {"cam01", "cam02"}); });
  EXPECT_NE(message.find("cam02.mp4"), std::string::npos) << message;
  EXPECT_NE(message.find("camera cam02"), std::string::npos) << message;
}

TEST(Footage, VideosWithCameraMapOffsetsAndFrameCounts) {
  test::ScratchDir dir("kcgmm_footage");
  write_clip(dir.file("cam01.mp4"), 10);
  write_clip(dir.file("cam02.mp4"), 8);
  const std::string root = dir.path().string();

  // Fewer frames than another camera: one error naming the shorter file and its camera.
  std::string message = test::input_error([&] { find_footage(root, {"cam01", "cam02"}); });
  EXPECT_NE(message.find("cam02.mp4"), std::string::npos) << message;
  EXPECT_NE(message.find("camera cam02 has 8 frames"), std::string::npos) << message;
  EXPECT_NE(message.find("camera cam01 has 10"), std::string::npos) << message;

  // The calibration's names mapped to the files; cam01 starts 2 frames in.
  FootageOptions options;
  options.camera_map = parse_camera_map("int_cam01_img=cam01,int_cam02_img=cam02");
  options.frame_offsets = parse_frame_offsets("cam01=2");
  const auto footage = find_footage(root, {"int_cam01_img", "int_cam02_img"}, options);
  ASSERT_EQ(footage.size(), 2u);
  EXPECT_EQ(footage[0].camera, "int_cam01_img");
  EXPECT_EQ(footage[0].offset, 2);
  EXPECT_EQ(footage[0].frames, 8);
  EXPECT_EQ(footage[1].frames, 8);
  EXPECT_TRUE(footage[0].video);
  EXPECT_EQ(footage[0].frame_name(3), "000003.png");
  // Frame 3 of the offset camera is its file's frame 5.
  FootageReader reader(footage[0]);
  const Image third = reader.read(3);
  EXPECT_LT(mean_abs_difference(third, pattern(96, 64, 5)), mean_abs_difference(third, pattern(96, 64, 3)));
  EXPECT_NE(test::input_error([&] { reader.read(1); }).find("read in order"), std::string::npos);

  // --count N: the first N of each, every camera must have them.
  FootageOptions first;
  first.frames = 8;
  EXPECT_EQ(find_footage(root, {"cam01", "cam02"}, first)[0].frames, 8);
  first.frames = 9;
  message = test::input_error([&] { find_footage(root, {"cam01", "cam02"}, first); });
  EXPECT_NE(message.find("cam02.mp4"), std::string::npos) << message;
  EXPECT_NE(message.find("fewer than the 9"), std::string::npos) << message;

  // Without camera names: every video in the folder, named by the map's inverse.
  const auto found = find_footage(root, {}, options);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].camera, "int_cam01_img");

  // A camera the folder lacks, an offset for nobody, a bad offset.
  EXPECT_NE(test::input_error([&] { find_footage(root, {"cam03"}); }).find("no footage for camera cam03"),
            std::string::npos);
  FootageOptions stray;
  stray.frame_offsets = {{"cam07", 1}};
  EXPECT_THROW(find_footage(root, {"cam01", "cam02"}, stray), OptionError);
  EXPECT_THROW(parse_frame_offsets("cam01=-1"), OptionError);
  EXPECT_THROW(parse_frame_offsets("cam01=x"), OptionError);
  EXPECT_THROW(parse_camera_map("a=b,a=c"), OptionError);
  EXPECT_THROW(parse_camera_map("ab"), OptionError);
}

TEST(Footage, FrameRateIsTheVideosCommonRate) {
  // The capture rate the pose records' "time" comes from (pipeline --images
  // with videos and no --fps): 25 fps videos give 25; PNG folders nothing; two
  // rates are refused, naming both files.
  test::ScratchDir dir("kcgmm_footage_rate");
  VideoWriterOptions at25;
  at25.fps = 25;
  for (const char* name : {"cam01", "cam02"}) {
    VideoWriter writer(dir.file(std::string(name) + ".mp4"), 96, 64, at25);
    for (int k = 0; k < 4; ++k) writer.write(pattern(96, 64, k));
    writer.close();
  }
  const auto footage = find_footage(dir.path().string(), {"cam01", "cam02"});
  EXPECT_NEAR(footage[0].fps, 25, 1e-9);
  EXPECT_NEAR(footage_frame_rate(footage), 25, 1e-9);
  write_clip(dir.file("cam03.mp4"), 4);  // 30 fps
  const std::string message = test::input_error([&] {
    footage_frame_rate(find_footage(dir.path().string(), {"cam01", "cam03"}));
  });
  EXPECT_NE(message.find("cam03.mp4"), std::string::npos) << message;
  EXPECT_NE(message.find("cam01.mp4"), std::string::npos) << message;
  EXPECT_NE(message.find("--fps"), std::string::npos) << message;
  fs::create_directories(dir.path() / "png" / "C1");
  for (int k = 0; k < 2; ++k) write_png(dir.file("png/C1/" + std::to_string(k) + ".png"), pattern(32, 16, k));
  EXPECT_EQ(footage_frame_rate(find_footage(dir.file("png"), {})), 0.0);
}

TEST(Footage, PngFoldersKeepTheirFrameNamesAndAVideoBesideAFolderIsAmbiguous) {
  test::ScratchDir dir("kcgmm_footage_png");
  fs::create_directories(dir.path() / "C1");
  // Unpadded numbers: natural order (frame_2 before frame_10), as tracking's.
  for (int k = 0; k < 12; ++k) write_png(dir.file("C1/frame_" + std::to_string(k) + ".png"), pattern(32, 16, k));
  const auto footage = find_footage(dir.path().string(), {});
  ASSERT_EQ(footage.size(), 1u);
  EXPECT_FALSE(footage[0].video);
  EXPECT_EQ(footage[0].frames, 12);
  EXPECT_EQ(footage[0].frame_name(2), "frame_2.png");
  EXPECT_EQ(footage[0].frame_name(10), "frame_10.png");
  EXPECT_EQ(FootageReader(footage[0]).read(1).pixels, pattern(32, 16, 1).pixels);  // lossless
  EXPECT_EQ(FootageReader(footage[0]).read(10).pixels, pattern(32, 16, 10).pixels);
  write_clip(dir.file("C1.mp4"), 12);
  EXPECT_NE(
      test::input_error([&] { find_footage(dir.path().string(), {"C1"}); }).find("both a video and a frame folder"),
      std::string::npos);
}

TEST(Footage, SilhouettesFromAVideoAgainstABackgroundPlate) {
  // A grey plate, a bright square that moves: the masks follow the square.
  test::ScratchDir dir("kcgmm_footage_silhouettes");
  fs::create_directories(dir.path() / "video");
  fs::create_directories(dir.path() / "background");
  const int w = 96, h = 64;
  Image plate(w, h, 3, 90);
  write_png(dir.file("background/C1.png"), plate);
  {
    VideoWriter writer(dir.file("video/C1.mp4"), w, h);
    for (int k = 0; k < 5; ++k) {
      Image frame = plate;
      for (int row = 20; row < 44; ++row)
        for (int col = 10 + 10 * k; col < 30 + 10 * k; ++col)
          for (int c = 0; c < 3; ++c) frame.at(col, row, c) = c == 0 ? 230 : 60;
      writer.write(frame);
    }
  }
  const auto report =
      extract_silhouettes(dir.file("video"), dir.file("background"), dir.file("sil"), SilhouetteOptions{});
  EXPECT_EQ(report.frames, 5u);
  for (int k = 0; k < 5; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "sil/C1/%06d.png", k);
    const Image mask = read_png(dir.file(name), 1);
    int wrong = 0;
    for (int row = 0; row < h; ++row)
      for (int col = 0; col < w; ++col) {
        const bool inside = row >= 20 && row < 44 && col >= 10 + 10 * k && col < 30 + 10 * k;
        wrong += (mask.at(col, row) >= 128) != inside;
      }
    // Of the square's 480 pixels: a one-pixel band along its 88-pixel edge at
    // most (yuv420p halves the chroma resolution; the red is in the chroma).
    EXPECT_LT(wrong, 100) << "frame " << k;
  }
}

}  // namespace
}  // namespace kcgmm
