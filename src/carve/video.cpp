// Video files in and out (video.hpp), through the FFmpeg module
// libkcgmm_ffmpeg.so (video_module.hpp), opened on first use.
#include <kcgmm/carve/video.hpp>
#include <kcgmm/core/error.hpp>

#include "carve/video_module.hpp"
#include "io/module_loader.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <vector>

namespace kcgmm {

namespace {

const video_module::Entry& ffmpeg(const std::string& file, const std::string& needed_for) {
  return io::module_entry<video_module::Entry>(file, needed_for);
}

// `image` turned clockwise by `degrees` (0, 90, 180, 270).
Image rotated(const Image& image, int degrees) {
  const int w = image.width, h = image.height, c = image.channels;
  Image out(degrees == 180 ? w : h, degrees == 180 ? h : w, c);
  out.source = image.source;
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      int x = col, y = row;
      if (degrees == 90) x = h - 1 - row, y = col;
      if (degrees == 180) x = w - 1 - col, y = h - 1 - row;
      if (degrees == 270) x = row, y = w - 1 - col;
      for (int k = 0; k < c; ++k) out.at(x, y, k) = image.at(col, row, k);
    }
  return out;
}

}  // namespace

bool is_video_file(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".mov";
}

struct VideoReader::State {
  std::string path;
  std::unique_ptr<video_module::Decoder> decoder;
  long position = 0;
};

VideoReader::VideoReader(const std::string& path, const std::string& camera) : state_(std::make_unique<State>()) {
  state_->path = path;
  const std::string what = camera.empty() ? "reading a video" : "reading camera " + camera + "'s video";
  state_->decoder = ffmpeg(path, what).open_decoder(path, camera);
}

VideoReader::~VideoReader() = default;
VideoReader::VideoReader(VideoReader&&) noexcept = default;
VideoReader& VideoReader::operator=(VideoReader&&) noexcept = default;

const VideoInfo& VideoReader::info() const { return state_->decoder->info(); }
const std::string& VideoReader::path() const { return state_->path; }
long VideoReader::position() const { return state_->position; }

bool VideoReader::read(Image& rgb) {
  State& s = *state_;
  Image stored;
  if (!s.decoder->decode(stored, s.position)) return false;
  const int degrees = s.decoder->info().rotation_deg;
  rgb = degrees == 0 ? std::move(stored) : rotated(stored, degrees);
  ++s.position;
  return true;
}

bool VideoReader::skip(long count) {
  State& s = *state_;
  for (long k = 0; k < count; ++k) {
    if (!s.decoder->drop(s.position)) return false;
    ++s.position;
  }
  return true;
}

struct VideoWriter::State {
  std::unique_ptr<video_module::Encoder> encoder;
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, const VideoWriterOptions& options)
    : state_(std::make_unique<State>()) {
  state_->encoder = ffmpeg(path, "writing a video").open_encoder(path, width, height, options);
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (...) {
  }
}

void VideoWriter::write(const Image& rgb) { state_->encoder->write(rgb); }

void VideoWriter::close() { state_->encoder->close(); }

std::size_t encode_png_folder(const std::string& folder, const std::string& path, const VideoWriterOptions& options) {
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) throw InputError(folder, "not a directory of PNG frames");
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    if (entry.is_regular_file() && entry.path().extension() == ".png") names.push_back(entry.path().string());
  std::sort(names.begin(), names.end());
  if (names.empty()) throw InputError(folder, "no .png frames to encode");
  std::optional<VideoWriter> writer;
  for (const std::string& name : names) {
    const Image image = read_png(name, 3);
    if (!writer) writer.emplace(path, image.width, image.height, options);
    writer->write(image);
  }
  writer->close();
  return names.size();
}

}  // namespace kcgmm
