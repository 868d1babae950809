// OpenCV views and structuring elements shared by the carve module's image
// steps (private): the silhouette cleanup, the seeded segmentation and the
// carver's grown masks.
#pragma once

#include <kcgmm/carve/image.hpp>

#include <opencv2/imgproc.hpp>

#include <cstdint>

namespace kcgmm::detail {

// The image's pixels as a cv::Mat, not copied (8-bit, 1 or 3 channels).
inline cv::Mat as_mat(const Image& image) {
  return cv::Mat(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<std::uint8_t*>(image.pixels.data()));
}

// A disk of `radius` pixels (2·radius + 1 wide).
inline cv::Mat disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

}  // namespace kcgmm::detail
