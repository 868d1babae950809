// Decoding one video file with libavformat/libavcodec/libswscale (video_module.hpp).
#include "carve/video_module.hpp"

#include <kcgmm/core/error.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/display.h>
#include <libavutil/imgutils.h>
#include <libswscale/swscale.h>
}

#include <cmath>
#include <filesystem>

namespace kcgmm::video_module {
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

class FfmpegDecoder final : public Decoder {
 public:
  FfmpegDecoder(const std::string& path, const std::string& camera) : path_(path), camera_(camera) {
    av_log_set_level(AV_LOG_ERROR);  // FFmpeg's notes on stderr would interleave with progress bars
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) fail("no such video file");
    open(true);
    info_.frames = count_packets();
    if (info_.frames == 0) fail("the video stream has no frames");
    open(false);
    if (!decode_next(0)) fail("no frame decodes");
    have_pending_ = true;
    const bool turned = info_.rotation_deg == 90 || info_.rotation_deg == 270;
    info_.width = turned ? frame_->height : frame_->width;
    info_.height = turned ? frame_->width : frame_->height;
  }

  ~FfmpegDecoder() override {
    sws_freeContext(scale_);
    av_frame_free(&frame_);
    av_packet_free(&packet_);
    avcodec_free_context(&codec_);
    avformat_close_input(&format_);
  }

  const VideoInfo& info() const override { return info_; }

  bool decode(Image& rgb, long index) override {
    if (!have_pending_ && !decode_next(index)) return false;
    have_pending_ = false;
    rgb = convert(index);
    return true;
  }

  bool drop(long index) override {
    if (!have_pending_ && !decode_next(index)) return false;
    have_pending_ = false;
    return true;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_, (camera_.empty() ? std::string() : "camera " + camera_ + ": ") + what);
  }

  void open(bool count_only) {
    if (format_) avformat_close_input(&format_);
    if (int rc = avformat_open_input(&format_, path_.c_str(), nullptr, nullptr); rc < 0)
      fail("cannot open as a video: " + av_message(rc));
    if (int rc = avformat_find_stream_info(format_, nullptr); rc < 0) fail("no stream information: " + av_message(rc));
    stream_ = av_find_best_stream(format_, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    if (stream_ < 0) fail("no video stream");
    if (count_only) return;
    const AVCodecParameters* parameters = format_->streams[stream_]->codecpar;
    const AVCodec* decoder = avcodec_find_decoder(parameters->codec_id);
    if (!decoder) fail(std::string("no decoder for codec ") + avcodec_get_name(parameters->codec_id));
    codec_ = avcodec_alloc_context3(decoder);
    if (!codec_ || avcodec_parameters_to_context(codec_, parameters) < 0) fail("cannot set up the decoder");
    codec_->thread_count = 1;  // cameras are decoded in parallel by the caller
    if (int rc = avcodec_open2(codec_, decoder, nullptr); rc < 0) fail("cannot open the decoder: " + av_message(rc));
    packet_ = av_packet_alloc();
    frame_ = av_frame_alloc();
    info_.codec = decoder->name;
    const AVRational rate = av_guess_frame_rate(format_, format_->streams[stream_], nullptr);
    info_.fps = rate.den > 0 && rate.num > 0 ? av_q2d(rate) : 0.0;
    info_.rotation_deg = display_rotation(format_->streams[stream_]);
  }

  long count_packets() {
    long count = 0;
    AVPacket* p = av_packet_alloc();
    while (av_read_frame(format_, p) >= 0) {
      // A packet the container marks for discarding (outside an mp4 edit list) is no frame.
      if (p->stream_index == stream_ && !(p->flags & AV_PKT_FLAG_DISCARD)) ++count;
      av_packet_unref(p);
    }
    av_packet_free(&p);
    return count;
  }

  // Decodes the next frame into frame_; false at the end of the stream.
  bool decode_next(long index) {
    while (!finished_) {
      const int rc = avcodec_receive_frame(codec_, frame_);
      if (rc == 0) return true;
      if (rc == AVERROR_EOF) {
        finished_ = true;
        break;
      }
      if (rc != AVERROR(EAGAIN)) fail("frame " + std::to_string(index) + " does not decode: " + av_message(rc));
      if (draining_) {
        finished_ = true;
        break;
      }
      const int read = av_read_frame(format_, packet_);
      if (read < 0) {
        draining_ = true;
        avcodec_send_packet(codec_, nullptr);
        continue;
      }
      if (packet_->stream_index == stream_) {
        const int sent = avcodec_send_packet(codec_, packet_);
        if (sent < 0 && sent != AVERROR(EAGAIN))
          fail("frame " + std::to_string(index) + " does not decode: " + av_message(sent));
      }
      av_packet_unref(packet_);
    }
    return false;
  }

  Image convert(long index) {
    const int w = frame_->width, h = frame_->height;
    const auto pixel_format = static_cast<AVPixelFormat>(frame_->format);
    scale_ = sws_getCachedContext(scale_, w, h, pixel_format, w, h, AV_PIX_FMT_RGB24,
                                  SWS_BILINEAR | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr, nullptr, nullptr);
    if (!scale_)
      fail(std::string("cannot convert pixel format ") +
           (av_get_pix_fmt_name(pixel_format) ? av_get_pix_fmt_name(pixel_format) : "?"));
    // The stream's colour matrix and range (phones: BT.709, limited range).
    const int matrix = frame_->colorspace == AVCOL_SPC_BT709 ? SWS_CS_ITU709 : SWS_CS_DEFAULT;
    const int full_range = frame_->color_range == AVCOL_RANGE_JPEG ? 1 : 0;
    sws_setColorspaceDetails(scale_, sws_getCoefficients(matrix), full_range, sws_getCoefficients(SWS_CS_DEFAULT), 1, 0,
                             1 << 16, 1 << 16);
    Image rgb(w, h, 3);
    std::uint8_t* planes[4] = {rgb.pixels.data(), nullptr, nullptr, nullptr};
    int strides[4] = {3 * w, 0, 0, 0};
    sws_scale(scale_, frame_->data, frame_->linesize, 0, h, planes, strides);
    rgb.source = path_ + "#" + std::to_string(index);
    return rgb;
  }

  std::string path_, camera_;
  VideoInfo info_;
  AVFormatContext* format_ = nullptr;
  AVCodecContext* codec_ = nullptr;
  SwsContext* scale_ = nullptr;
  AVPacket* packet_ = nullptr;
  AVFrame* frame_ = nullptr;
  int stream_ = -1;
  bool draining_ = false, finished_ = false;
  // A frame decoded ahead (the first one, decoded at open to prove the file decodes).
  bool have_pending_ = false;
};

}  // namespace

std::unique_ptr<Decoder> open_ffmpeg_decoder(const std::string& path, const std::string& camera) {
  return std::make_unique<FfmpegDecoder>(path, camera);
}

}  // namespace kcgmm::video_module
