#include "fit/fast_exp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using namespace kcgmm;

namespace {

// Largest |fast_exp(x) − exp(max(x, −80))| / exp(max(x, −80)) over `in`, the
// reference in double; through the library's array version (the clone the
// E-step runs on this CPU).
double worst_relative_error(const std::vector<float>& in, float* worst_x) {
  std::vector<float> out(in.size());
  fast_exp(in.data(), out.data(), in.size());
  double worst = 0;
  for (std::size_t k = 0; k < in.size(); ++k) {
    const double x = std::min(std::max(static_cast<double>(in[k]), double(kExpMin)), double(kExpMax));
    const double ref = std::exp(x);
    const double err = std::abs(static_cast<double>(out[k]) - ref) / ref;
    if (!(err <= worst)) {  // NaN counts as the worst
      worst = std::isnan(err) ? std::numeric_limits<double>::infinity() : err;
      *worst_x = in[k];
    }
  }
  return worst;
}

std::vector<float> grid(double lo, double hi, int n) {
  std::vector<float> v(n);
  for (int k = 0; k < n; ++k) v[k] = static_cast<float>(lo + (hi - lo) * k / (n - 1.0));
  return v;
}

}  // namespace

TEST(FastExp, RelativeErrorBelowTwoTimesTenToTheMinusSevenOverTheWholeRange) {
  float at = 0;
  const double worst = worst_relative_error(grid(kExpMin, kExpMax, 2'000'003), &at);
  EXPECT_LT(worst, 2e-7) << "at x = " << at;
}

TEST(FastExp, AccurateNearZeroWhereTheEStepArgumentsLie) {
  // Responsibilities are exp(log p − max log p): arguments in [−30, 0] matter most.
  float at = 0;
  EXPECT_LT(worst_relative_error(grid(-30, 0, 1'000'001), &at), 2e-7) << "at x = " << at;
  EXPECT_LT(worst_relative_error(grid(-1e-3, 1e-3, 100'001), &at), 2e-7) << "at x = " << at;
}

TEST(FastExp, ExactAtZeroAndAtIntegerMultiplesOfLn2) {
  float one = 0;
  const float zero = 0.f;
  fast_exp(&zero, &one, 1);
  EXPECT_EQ(one, 1.f);
  // exp(k ln 2) = 2^k: only the polynomial's tiny r = x − k ln2 contributes error.
  for (int k = -100; k <= 120; k += 11) {
    const float x = static_cast<float>(k * std::log(2.0));
    EXPECT_NEAR(fast_exp(x) / std::ldexp(1.0, k), std::exp(double(x)) / std::ldexp(1.0, k), 2e-7) << "k = " << k;
  }
}

TEST(FastExp, ClampsBelowMinusEightyAndAboveEightyEight) {
  const std::vector<float> in = {-80.5f,
                                 -100.f,
                                 -1e4f,
                                 -std::numeric_limits<float>::infinity(),
                                 88.5f,
                                 1e4f,
                                 std::numeric_limits<float>::infinity()};
  std::vector<float> out(in.size());
  fast_exp(in.data(), out.data(), in.size());
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(out[k] / std::exp(-80.0), 1.0, 2e-7) << "x = " << in[k];
  for (std::size_t k = 4; k < in.size(); ++k) EXPECT_NEAR(out[k] / std::exp(88.0), 1.0, 2e-7) << "x = " << in[k];
  float at = 0;  // and the whole region below the clamp, densely
  EXPECT_LT(worst_relative_error(grid(-200, kExpMin, 100'001), &at), 2e-7) << "at x = " << at;
}

TEST(FastExp, NotANumberStaysNotANumber) {
  const float in = std::numeric_limits<float>::quiet_NaN();
  float out = 0;
  fast_exp(&in, &out, 1);
  EXPECT_TRUE(std::isnan(out));
}

TEST(FastExp, InlineVersionAgreesWithTheLibraryCloneToOneUlp) {
  const std::vector<float> in = grid(-79.9, 87.9, 100'001);
  std::vector<float> out(in.size());
  fast_exp(in.data(), out.data(), in.size());
  for (std::size_t k = 0; k < in.size(); ++k)
    ASSERT_LE(std::abs(fast_exp(in[k]) - out[k]),
              1.01f * (std::nextafter(out[k], std::numeric_limits<float>::infinity()) - out[k]))
        << "x = " << in[k];
}
