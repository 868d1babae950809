// Video decoding through FFmpeg's libavformat/libavcodec/libswscale (video.hpp).
#include <kcgmm/carve/video.hpp>
#include <kcgmm/core/error.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/display.h>
#include <libavutil/imgutils.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace kcgmm {

namespace {

std::string av_message(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, text, sizeof text);
  return text;
}

// The display rotation ffmpeg's autorotate applies (clockwise degrees).
int display_rotation(const AVStream* stream) {
  const std::uint8_t* matrix = av_stream_get_side_data(stream, AV_PKT_DATA_DISPLAYMATRIX, nullptr);
  if (!matrix) return 0;
  const double theta = -av_display_rotation_get(reinterpret_cast<const std::int32_t*>(matrix));
  if (!std::isfinite(theta)) return 0;
  int degrees = static_cast<int>(std::lround(theta / 90.0)) * 90 % 360;
  return degrees < 0 ? degrees + 360 : degrees;
}

// `image` turned clockwise by `degrees` (0, 90, 180, 270).
Image rotated(const Image& image, int degrees) {
  if (degrees == 0) return image;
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
  std::string path, camera;
  VideoInfo info;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  SwsContext* scale = nullptr;
  AVPacket* packet = nullptr;
  AVFrame* frame = nullptr;
  int stream = -1;
  long position = 0;
  bool draining = false, finished = false;
  // A frame decoded ahead (the first one, decoded at open to prove the file decodes).
  bool have_pending = false;

  ~State() {
    sws_freeContext(scale);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    avformat_close_input(&format);
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path, (camera.empty() ? std::string() : "camera " + camera + ": ") + what);
  }

  void open(bool count_only) {
    if (format) avformat_close_input(&format);
    if (int rc = avformat_open_input(&format, path.c_str(), nullptr, nullptr); rc < 0)
      fail("cannot open as a video: " + av_message(rc));
    if (int rc = avformat_find_stream_info(format, nullptr); rc < 0) fail("no stream information: " + av_message(rc));
    stream = av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    if (stream < 0) fail("no video stream");
    if (count_only) return;
    const AVCodecParameters* parameters = format->streams[stream]->codecpar;
    const AVCodec* decoder = avcodec_find_decoder(parameters->codec_id);
    if (!decoder) fail(std::string("no decoder for codec ") + avcodec_get_name(parameters->codec_id));
    codec = avcodec_alloc_context3(decoder);
    if (!codec || avcodec_parameters_to_context(codec, parameters) < 0) fail("cannot set up the decoder");
    codec->thread_count = 1;  // cameras are decoded in parallel by the caller
    if (int rc = avcodec_open2(codec, decoder, nullptr); rc < 0) fail("cannot open the decoder: " + av_message(rc));
    packet = av_packet_alloc();
    frame = av_frame_alloc();
    info.codec = decoder->name;
    const AVRational rate = av_guess_frame_rate(format, format->streams[stream], nullptr);
    info.fps = rate.den > 0 && rate.num > 0 ? av_q2d(rate) : 0.0;
    info.rotation_deg = display_rotation(format->streams[stream]);
  }

  long count_packets() {
    long count = 0;
    AVPacket* p = av_packet_alloc();
    while (av_read_frame(format, p) >= 0) {
      // A packet the container marks for discarding (outside an mp4 edit list) is no frame.
      if (p->stream_index == stream && !(p->flags & AV_PKT_FLAG_DISCARD)) ++count;
      av_packet_unref(p);
    }
    av_packet_free(&p);
    return count;
  }

  // Decodes the next frame into `frame`; false at the end of the stream.
  bool decode_next() {
    while (!finished) {
      const int rc = avcodec_receive_frame(codec, frame);
      if (rc == 0) return true;
      if (rc == AVERROR_EOF) {
        finished = true;
        break;
      }
      if (rc != AVERROR(EAGAIN)) fail("frame " + std::to_string(position) + " does not decode: " + av_message(rc));
      if (draining) {
        finished = true;
        break;
      }
      const int read = av_read_frame(format, packet);
      if (read < 0) {
        draining = true;
        avcodec_send_packet(codec, nullptr);
        continue;
      }
      if (packet->stream_index == stream) {
        const int sent = avcodec_send_packet(codec, packet);
        if (sent < 0 && sent != AVERROR(EAGAIN))
          fail("frame " + std::to_string(position) + " does not decode: " + av_message(sent));
      }
      av_packet_unref(packet);
    }
    return false;
  }

  Image convert() {
    const int w = frame->width, h = frame->height;
    const auto pixel_format = static_cast<AVPixelFormat>(frame->format);
    scale = sws_getCachedContext(scale, w, h, pixel_format, w, h, AV_PIX_FMT_RGB24,
                                 SWS_BILINEAR | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr, nullptr, nullptr);
    if (!scale)
      fail(std::string("cannot convert pixel format ") +
           (av_get_pix_fmt_name(pixel_format) ? av_get_pix_fmt_name(pixel_format) : "?"));
    // The stream's colour matrix and range (phones: BT.709, limited range).
    const int matrix = frame->colorspace == AVCOL_SPC_BT709 ? SWS_CS_ITU709 : SWS_CS_DEFAULT;
    const int full_range = frame->color_range == AVCOL_RANGE_JPEG ? 1 : 0;
    sws_setColorspaceDetails(scale, sws_getCoefficients(matrix), full_range, sws_getCoefficients(SWS_CS_DEFAULT), 1, 0,
                             1 << 16, 1 << 16);
    Image rgb(w, h, 3);
    std::uint8_t* planes[4] = {rgb.pixels.data(), nullptr, nullptr, nullptr};
    int strides[4] = {3 * w, 0, 0, 0};
    sws_scale(scale, frame->data, frame->linesize, 0, h, planes, strides);
    rgb.source = path + "#" + std::to_string(position);
    return rotated(rgb, info.rotation_deg);
  }
};

VideoReader::VideoReader(const std::string& path, const std::string& camera) : state_(std::make_unique<State>()) {
  av_log_set_level(AV_LOG_ERROR);  // FFmpeg's notes on stderr would interleave with progress bars
  State& s = *state_;
  s.path = path;
  s.camera = camera;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) s.fail("no such video file");
  s.open(true);
  s.info.frames = s.count_packets();
  if (s.info.frames == 0) s.fail("the video stream has no frames");
  s.open(false);
  if (!s.decode_next()) s.fail("no frame decodes");
  s.have_pending = true;
  const bool turned = s.info.rotation_deg == 90 || s.info.rotation_deg == 270;
  s.info.width = turned ? s.frame->height : s.frame->width;
  s.info.height = turned ? s.frame->width : s.frame->height;
}

VideoReader::~VideoReader() = default;
VideoReader::VideoReader(VideoReader&&) noexcept = default;
VideoReader& VideoReader::operator=(VideoReader&&) noexcept = default;

const VideoInfo& VideoReader::info() const { return state_->info; }
const std::string& VideoReader::path() const { return state_->path; }
long VideoReader::position() const { return state_->position; }

bool VideoReader::read(Image& rgb) {
  State& s = *state_;
  if (!s.have_pending && !s.decode_next()) return false;
  s.have_pending = false;
  rgb = s.convert();
  ++s.position;
  return true;
}

bool VideoReader::skip(long count) {
  State& s = *state_;
  for (long k = 0; k < count; ++k) {
    if (!s.have_pending && !s.decode_next()) return false;
    s.have_pending = false;
    ++s.position;
  }
  return true;
}

}  // namespace kcgmm
