// JPEG encoding of an RGB image in memory (libjpeg-turbo), for the pictures the
// report embeds: a photo is ~10× smaller as JPEG than as PNG.
#pragma once

#include <kcgmm/carve/image.hpp>

#include <cstdint>
#include <vector>

namespace kcgmm::report {

// `image` has 3 channels (RGB); quality in [1, 100]. Throws Error on failure.
std::vector<std::uint8_t> encode_jpeg(const Image& image, int quality);

}  // namespace kcgmm::report
