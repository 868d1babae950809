// The FFmpeg module's interface (private to src/carve; module_loader.hpp says why
// FFmpeg is a module): what libkcgmm_ffmpeg.so (src/carve/ffmpeg/) exports and
// video.cpp calls. The module is built by the same build with the same compiler
// and standard library, so C++ types (strings, Image, unique_ptr, InputError)
// cross the boundary; `version` refuses a module left over from another build.
#pragma once

#include <kcgmm/carve/image.hpp>
#include <kcgmm/carve/video.hpp>

#include <memory>
#include <string>

namespace kcgmm::video_module {

// One video file being decoded. Throws InputError naming the file and the camera.
class Decoder {
 public:
  virtual ~Decoder() = default;
  // The sizes are those of the turned picture (info().rotation_deg applied).
  virtual const VideoInfo& info() const = 0;
  // The next frame as stored in the file (RGB, not yet turned); false after the last.
  // `index` is the frame's number, for errors.
  virtual bool decode(Image& rgb, long index) = 0;
  // Decodes the next frame without converting it; false after the last.
  virtual bool drop(long index) = 0;
};

// One video file being encoded. Throws InputError naming the file.
class Encoder {
 public:
  virtual ~Encoder() = default;
  virtual void write(const Image& rgb) = 0;  // RGB, the size given at open
  virtual void close() = 0;                  // flush and trailer; once
};

struct Entry {
  static constexpr int kVersion = 1;
  static constexpr const char* kModule = "kcgmm_ffmpeg";  // libkcgmm_ffmpeg.so
  static constexpr const char* kSymbol = "kcgmm_ffmpeg_entry";
  int version = kVersion;
  // Opens, counts the frames and decodes the first (kept for the first decode()).
  std::unique_ptr<Decoder> (*open_decoder)(const std::string& path, const std::string& camera) = nullptr;
  std::unique_ptr<Encoder> (*open_encoder)(const std::string& path, int width, int height,
                                           const VideoWriterOptions& options) = nullptr;
};

}  // namespace kcgmm::video_module
