// Encoding RGB frames with libavcodec/libavformat (video.hpp).
#include <kcgmm/carve/video.hpp>
#include <kcgmm/core/error.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <vector>

namespace kcgmm {

struct VideoWriter::State {
  std::string path;
  int width = 0, height = 0;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  SwsContext* scale = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  long next_pts = 0;
  bool open = false;

  [[noreturn]] void fail(const std::string& what) const { throw InputError(path, what); }

  void drain(bool flush) {
    if (flush) avcodec_send_frame(codec, nullptr);
    while (true) {
      const int rc = avcodec_receive_packet(codec, packet);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) fail("encoding failed");
      // Every frame lasts one tick: without a duration the mp4 muxer's edit
      // list ends at the last frame's start and readers drop that frame.
      if (packet->duration == 0) packet->duration = 1;
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      if (av_interleaved_write_frame(format, packet) < 0) fail("cannot write a packet");
    }
  }

  ~State() {
    sws_freeContext(scale);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    if (format && !(format->oformat->flags & AVFMT_NOFILE)) avio_closep(&format->pb);
    avformat_free_context(format);
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, const VideoWriterOptions& options)
    : state_(std::make_unique<State>()) {
  av_log_set_level(AV_LOG_ERROR);  // x264's statistics are not for our stderr
  State& s = *state_;
  s.path = path;
  s.width = width;
  s.height = height;
  if (avformat_alloc_output_context2(&s.format, nullptr, nullptr, path.c_str()) < 0 || !s.format)
    s.fail("no container for this file name");
  const AVCodec* encoder = avcodec_find_encoder_by_name(options.codec.c_str());
  if (!encoder) s.fail("no encoder " + options.codec);
  s.stream = avformat_new_stream(s.format, nullptr);
  s.codec = avcodec_alloc_context3(encoder);
  if (!s.stream || !s.codec) s.fail("out of memory");
  s.codec->width = width;
  s.codec->height = height;
  s.codec->pix_fmt = AV_PIX_FMT_YUV420P;
  const int fps_milli = static_cast<int>(std::lround(options.fps * 1000));
  s.codec->time_base = AVRational{1000, fps_milli};
  s.codec->framerate = AVRational{fps_milli, 1000};
  s.codec->thread_count = 1;
  if (s.format->oformat->flags & AVFMT_GLOBALHEADER) s.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  av_opt_set(s.codec->priv_data, "preset", options.preset.c_str(), 0);
  av_opt_set(s.codec->priv_data, "crf", std::to_string(options.crf).c_str(), 0);
  if (avcodec_open2(s.codec, encoder, nullptr) < 0) s.fail("cannot open encoder " + options.codec);
  if (avcodec_parameters_from_context(s.stream->codecpar, s.codec) < 0) s.fail("cannot set stream parameters");
  s.stream->time_base = s.codec->time_base;
  if (!(s.format->oformat->flags & AVFMT_NOFILE) && avio_open(&s.format->pb, path.c_str(), AVIO_FLAG_WRITE) < 0)
    s.fail("cannot create the file");
  if (avformat_write_header(s.format, nullptr) < 0) s.fail("cannot write the header");
  s.frame = av_frame_alloc();
  s.packet = av_packet_alloc();
  s.frame->format = AV_PIX_FMT_YUV420P;
  s.frame->width = width;
  s.frame->height = height;
  if (av_frame_get_buffer(s.frame, 0) < 0) s.fail("out of memory");
  s.scale = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr,
                           nullptr, nullptr);
  s.open = true;
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (...) {
  }
}

void VideoWriter::write(const Image& rgb) {
  State& s = *state_;
  if (!s.open) s.fail("write after close");
  if (rgb.channels != 3 || rgb.width != s.width || rgb.height != s.height) s.fail("frame of another size or not RGB");
  if (av_frame_make_writable(s.frame) < 0) s.fail("out of memory");
  const std::uint8_t* planes[1] = {rgb.pixels.data()};
  const int strides[1] = {3 * rgb.width};
  sws_scale(s.scale, planes, strides, 0, rgb.height, s.frame->data, s.frame->linesize);
  s.frame->pts = s.next_pts++;
  if (avcodec_send_frame(s.codec, s.frame) < 0) s.fail("encoding failed");
  s.drain(false);
}

void VideoWriter::close() {
  State& s = *state_;
  if (!s.open) return;
  s.open = false;
  s.drain(true);
  if (av_write_trailer(s.format) < 0) s.fail("cannot write the trailer");
}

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
