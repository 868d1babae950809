// Video files in: one camera's frames decoded to RGB, in order.
//
// Decoding is FFmpeg's (libavformat demuxes .mp4/.avi/.mkv/.mov, libavcodec
// decodes H.264, HEVC, MJPEG, …, libswscale converts any pixel format to
// 8-bit RGB with the stream's colour matrix and range). Debian's per-library
// -dev packages rather than OpenCV's videoio, which pulls the same FFmpeg
// libraries plus GStreamer, GDAL and the imgcodecs codecs (README, design).
//
// Frames are read sequentially (a video is a stream: seeking in H.264 means
// decoding from the previous key frame anyway); memory is one decoder and one
// frame. The frame count is the number of the video stream's packets, counted
// by demuxing the whole file when it is opened (cheap: nothing is decoded), so
// that a camera with fewer frames than another is refused before any output.
// A display-matrix rotation (phones store portrait video as rotated landscape)
// is applied, so frames come out as the camera saw them and the sizes are
// those of the turned picture.
//
// VideoWriter encodes RGB frames (`kcgmm synth body --video`, the tests' H.264
// clips): the container follows the extension (.mp4, .avi, .mkv), the codec is
// an FFmpeg encoder name ("libx264": H.264, yuv420p, as phones record; Debian's
// libavcodec links libx264); every frame has the first one's size, even width
// and height.
#pragma once

#include <kcgmm/carve/image.hpp>

#include <memory>
#include <string>

namespace kcgmm {

struct VideoInfo {
  int width = 0, height = 0;  // of the decoded (and turned) frames
  long frames = 0;            // video packets in the file
  double fps = 0;             // average frame rate (0 when the file does not say)
  int rotation_deg = 0;       // display rotation applied (0, 90, 180, 270)
  std::string codec;          // e.g. "h264"
};

// True for the file extensions read as video (.mp4, .avi, .mkv, .mov; any case).
bool is_video_file(const std::string& path);

class VideoReader {
 public:
  // Opens `path` and counts its frames. `camera` (may be empty) is named in
  // every error: InputError(path, "camera <camera>: <what>") for a missing
  // file, a file FFmpeg cannot read, no video stream, no decoder, or a first
  // frame that does not decode.
  explicit VideoReader(const std::string& path, const std::string& camera = "");
  ~VideoReader();
  VideoReader(VideoReader&&) noexcept;
  VideoReader& operator=(VideoReader&&) noexcept;

  const VideoInfo& info() const;
  const std::string& path() const;
  // The next frame as RGB (channels 3, `source` = "path#frame"); false after
  // the last frame. Throws InputError naming the file, the camera and the
  // frame when a frame does not decode.
  bool read(Image& rgb);
  // Decodes and drops `count` frames; false when the video ends first.
  bool skip(long count);
  long position() const;  // frames returned or skipped so far

 private:
  struct State;
  std::unique_ptr<State> state_;
};

struct VideoWriterOptions {
  std::string codec = "libx264";
  double fps = 30;
  int crf = 23;  // x264's constant rate factor: 23 is its default quality
  std::string preset = "veryfast";
};

class VideoWriter {
 public:
  // Throws InputError(path, ...) when the file or the encoder cannot be opened.
  VideoWriter(const std::string& path, int width, int height, const VideoWriterOptions& options = {});
  ~VideoWriter();
  void write(const Image& rgb);  // channels 3, the writer's size
  void close();                  // flushes the encoder and writes the trailer (also by the destructor)

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Encodes folder/*.png (name order, RGB) as the video `path`; returns the frame
// count. Throws InputError naming a bad PNG or the video file.
std::size_t encode_png_folder(const std::string& folder, const std::string& path,
                              const VideoWriterOptions& options = {});

}  // namespace kcgmm
