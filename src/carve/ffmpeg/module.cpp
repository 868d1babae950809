// libkcgmm_ffmpeg.so's one exported symbol: the table video.cpp calls (video_module.hpp).
#include "carve/video_module.hpp"

namespace kcgmm::video_module {

std::unique_ptr<Decoder> open_ffmpeg_decoder(const std::string& path, const std::string& camera);
std::unique_ptr<Encoder> open_ffmpeg_encoder(const std::string& path, int width, int height,
                                             const VideoWriterOptions& options);

}  // namespace kcgmm::video_module

extern "C" __attribute__((visibility("default"))) const kcgmm::video_module::Entry* kcgmm_ffmpeg_entry() {
  static const kcgmm::video_module::Entry entry{kcgmm::video_module::Entry::kVersion,
                                                kcgmm::video_module::open_ffmpeg_decoder,
                                                kcgmm::video_module::open_ffmpeg_encoder};
  return &entry;
}
