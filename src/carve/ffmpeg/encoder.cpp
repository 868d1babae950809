// Encoding RGB frames with libavcodec/libavformat (video_module.hpp).
#include "carve/video_module.hpp"

#include <kcgmm/core/error.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cmath>

namespace kcgmm::video_module {
namespace {

class FfmpegEncoder final : public Encoder {
 public:
  FfmpegEncoder(const std::string& path, int width, int height, const VideoWriterOptions& options)
      : path_(path), width_(width), height_(height) {
    av_log_set_level(AV_LOG_ERROR);  // x264's statistics are not for our stderr
    if (avformat_alloc_output_context2(&format_, nullptr, nullptr, path.c_str()) < 0 || !format_)
      fail("no container for this file name");
    const AVCodec* encoder = avcodec_find_encoder_by_name(options.codec.c_str());
    if (!encoder) fail("no encoder " + options.codec);
    stream_ = avformat_new_stream(format_, nullptr);
    codec_ = avcodec_alloc_context3(encoder);
    if (!stream_ || !codec_) fail("out of memory");
    codec_->width = width;
    codec_->height = height;
    codec_->pix_fmt = AV_PIX_FMT_YUV420P;
    const int fps_milli = static_cast<int>(std::lround(options.fps * 1000));
    codec_->time_base = AVRational{1000, fps_milli};
    codec_->framerate = AVRational{fps_milli, 1000};
    codec_->thread_count = 1;
    if (format_->oformat->flags & AVFMT_GLOBALHEADER) codec_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    av_opt_set(codec_->priv_data, "preset", options.preset.c_str(), 0);
    av_opt_set(codec_->priv_data, "crf", std::to_string(options.crf).c_str(), 0);
    if (avcodec_open2(codec_, encoder, nullptr) < 0) fail("cannot open encoder " + options.codec);
    if (avcodec_parameters_from_context(stream_->codecpar, codec_) < 0) fail("cannot set stream parameters");
    stream_->time_base = codec_->time_base;
    if (!(format_->oformat->flags & AVFMT_NOFILE) && avio_open(&format_->pb, path.c_str(), AVIO_FLAG_WRITE) < 0)
      fail("cannot create the file");
    if (avformat_write_header(format_, nullptr) < 0) fail("cannot write the header");
    frame_ = av_frame_alloc();
    packet_ = av_packet_alloc();
    frame_->format = AV_PIX_FMT_YUV420P;
    frame_->width = width;
    frame_->height = height;
    if (av_frame_get_buffer(frame_, 0) < 0) fail("out of memory");
    scale_ = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr,
                            nullptr, nullptr);
    open_ = true;
  }

  ~FfmpegEncoder() override {
    sws_freeContext(scale_);
    av_frame_free(&frame_);
    av_packet_free(&packet_);
    avcodec_free_context(&codec_);
    if (format_ && !(format_->oformat->flags & AVFMT_NOFILE)) avio_closep(&format_->pb);
    avformat_free_context(format_);
  }

  void write(const Image& rgb) override {
    if (!open_) fail("write after close");
    if (rgb.channels != 3 || rgb.width != width_ || rgb.height != height_) fail("frame of another size or not RGB");
    if (av_frame_make_writable(frame_) < 0) fail("out of memory");
    const std::uint8_t* planes[1] = {rgb.pixels.data()};
    const int strides[1] = {3 * rgb.width};
    sws_scale(scale_, planes, strides, 0, rgb.height, frame_->data, frame_->linesize);
    frame_->pts = next_pts_++;
    if (avcodec_send_frame(codec_, frame_) < 0) fail("encoding failed");
    drain(false);
  }

  void close() override {
    if (!open_) return;
    open_ = false;
    drain(true);
    if (av_write_trailer(format_) < 0) fail("cannot write the trailer");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path_, what); }

  void drain(bool flush) {
    if (flush) avcodec_send_frame(codec_, nullptr);
    while (true) {
      const int rc = avcodec_receive_packet(codec_, packet_);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) fail("encoding failed");
      // Every frame lasts one tick: without a duration the mp4 muxer's edit
      // list ends at the last frame's start and readers drop that frame.
      if (packet_->duration == 0) packet_->duration = 1;
      av_packet_rescale_ts(packet_, codec_->time_base, stream_->time_base);
      packet_->stream_index = stream_->index;
      if (av_interleaved_write_frame(format_, packet_) < 0) fail("cannot write a packet");
    }
  }

  std::string path_;
  int width_ = 0, height_ = 0;
  AVFormatContext* format_ = nullptr;
  AVCodecContext* codec_ = nullptr;
  AVStream* stream_ = nullptr;
  SwsContext* scale_ = nullptr;
  AVFrame* frame_ = nullptr;
  AVPacket* packet_ = nullptr;
  long next_pts_ = 0;
  bool open_ = false;
};

}  // namespace

std::unique_ptr<Encoder> open_ffmpeg_encoder(const std::string& path, int width, int height,
                                             const VideoWriterOptions& options) {
  return std::make_unique<FfmpegEncoder>(path, width, height, options);
}

}  // namespace kcgmm::video_module
