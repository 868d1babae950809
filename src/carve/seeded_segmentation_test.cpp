// Model-seeded GrabCut: from a seed smaller than the subject, the cut finds the
// subject's outline, and leaves out another figure outside the padded box.
#include <kcgmm/carve/seeded_segmentation.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/report/overlay.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace kcgmm {
namespace {

bool in_ellipse(int col, int row, double cx, double cy, double ax, double ay) {
  const double x = (col - cx) / ax, y = (row - cy) / ay;
  return x * x + y * y <= 1;
}

TEST(SeededSegmentation, GrowsAnUndersizedSeedToTheSubjectAndIgnoresABystander) {
  const int w = 240, h = 320;
  std::mt19937 random(7);
  std::uniform_int_distribution<int> noise(-12, 12);
  Image frame(w, h, 3), truth(w, h, 1), seed(w, h, 1);
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      // A cluttered-ish background: grey-blue stripes; the subject skin-coloured; a
      // bystander of the same colour far to the right.
      const bool subject = in_ellipse(col, row, 100, 160, 35, 110);
      const bool bystander = in_ellipse(col, row, 215, 160, 15, 80);
      std::uint8_t rgb[3] = {static_cast<std::uint8_t>(70 + 30 * ((col / 12) % 2)), 90, 120};
      if (subject || bystander) rgb[0] = 210, rgb[1] = 160, rgb[2] = 130;
      for (int k = 0; k < 3; ++k)
        frame.at(col, row, k) = static_cast<std::uint8_t>(std::clamp(rgb[k] + noise(random), 0, 255));
      truth.at(col, row) = subject ? 255 : 0;
      seed.at(col, row) = in_ellipse(col, row, 104, 165, 24, 90) ? 255 : 0;  // off-centre, 70 % of the size
    }
  SeededSegmentationOptions options;
  options.box_padding = 0.3;  // a seed at 70 % of the subject's size needs the box padded past the subject
  const Image mask = seeded_silhouette(frame, seed, nullptr, options);
  const double seed_iou = mask_iou(truth, seed), cut_iou = mask_iou(truth, mask);
  EXPECT_LT(seed_iou, 0.7);
  EXPECT_GT(cut_iou, 0.9) << "seed " << seed_iou;
  int bystander = 0;
  for (int row = 0; row < h; ++row)
    for (int col = 200; col < w; ++col) bystander += mask.at(col, row) >= 128;
  EXPECT_EQ(bystander, 0);
  // An empty seed gives an empty mask; sizes must agree.
  EXPECT_TRUE(std::isnan(mask_iou(seeded_silhouette(frame, Image(w, h, 1), nullptr, options), Image(w, h, 1))));
  EXPECT_THROW(seeded_silhouette(frame, Image(10, 10, 1), nullptr, options), InputError);
  options.iterations = 0;
  EXPECT_THROW(seeded_silhouette(frame, seed, nullptr, options), OptionError);
}

}  // namespace
}  // namespace kcgmm
