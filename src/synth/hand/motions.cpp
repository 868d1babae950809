// Built-in synthetic motions: the paper's wave and smooth random motion
// (synth/hand.hpp documents both).
#include "hand_joints.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/hand.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kcgmm {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kDefaultRange = 20.0 * kDeg;

void check_frames(int frames, const char* motion) {
  if (frames < 1)
    throw OptionError(std::string(motion) + " motion needs at least 1 frame, got " + std::to_string(frames));
}

// SplitMix64 (Steele, Lea, Flood 2014): bit-exact everywhere, unlike the
// distributions of <random>.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

// s(t) = Σ_k w_k sin(2π t / P_k + φ_k), Σ w_k = 1, so |s| ≤ 1 and
// |s(t+1) − s(t)| ≤ max_k 2π / P_k ≤ 2π / kMinPeriod.
struct SmoothSignal {
  static constexpr int kTerms = 3;
  static constexpr double kMinPeriod = 60, kMaxPeriod = 240;
  std::array<double, kTerms> weight{}, period{}, phase{};

  explicit SmoothSignal(SplitMix64& rng) {
    double total = 0;
    for (int k = 0; k < kTerms; ++k) {
      weight[k] = rng.uniform(0.5, 1.0);
      period[k] = rng.uniform(kMinPeriod, kMaxPeriod);
      phase[k] = rng.uniform(0.0, 2.0 * std::numbers::pi);
      total += weight[k];
    }
    for (double& w : weight) w /= total;
  }
  double operator()(int t) const {
    double s = 0;
    for (int k = 0; k < kTerms; ++k) s += weight[k] * std::sin(2.0 * std::numbers::pi * t / period[k] + phase[k]);
    return s;
  }
};

}  // namespace

std::vector<std::vector<std::array<double, 2>>> joint_ranges(const Model& model) {
  std::vector<std::vector<std::array<double, 2>>> ranges;
  for (const Joint& J : model.joints) {
    const std::size_t dof = std::size_t(degrees_of_freedom(J.type));
    if (J.range.size() == dof) {
      ranges.push_back(J.range);
    } else {
      ranges.emplace_back(dof, std::array<double, 2>{-kDefaultRange, kDefaultRange});
    }
  }
  return ranges;
}

JointAngles clamp_to_ranges(const Model& model, JointAngles q) {
  const auto ranges = joint_ranges(model);
  for (std::size_t j = 0; j < q.angles.size() && j < ranges.size(); ++j)
    for (std::size_t d = 0; d < q.angles[j].size() && d < ranges[j].size(); ++d)
      q.angles[j][d] = std::clamp(q.angles[j][d], ranges[j][d][0], ranges[j][d][1]);
  return q;
}

std::vector<JointAngles> wave_motion(const Model& model, int frames) {
  check_frames(frames, "wave");
  const synth::HandJoints hand = synth::find_hand_joints(model, "wave motion");
  const auto ranges = joint_ranges(model);
  // The upper flexion limit a joint is driven to: 90° or its range's end.
  auto top = [&](int joint) { return std::min(90.0 * kDeg, ranges[joint][0][1]); };

  // Time τ ∈ [0, 1]. Finger f starts after delay δ_f and flexes in two cycles of
  // a raised cosine over a window of length W; g = u^0.6 widens the peaks so that
  // all fingers are past 80° together although each lags the one before.
  constexpr double kWindow = 0.86, kFingerDelay = 0.03, kThumbDelay = 0.10, kSharpness = 0.6;
  auto flexion = [&](double tau, double delay) {
    const double x = (tau - delay) / kWindow;
    if (x <= 0 || x >= 1) return 0.0;
    const double u = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * 2.0 * x));
    return std::pow(u, kSharpness);
  };
  // Open hand: fingers spread (positive abduction is toward the little finger),
  // closing together as they flex.
  constexpr std::array<double, 4> kSpread = {-10 * kDeg, -3 * kDeg, 5 * kDeg, 12 * kDeg};

  std::vector<JointAngles> motion;
  motion.reserve(std::size_t(frames));
  for (int t = 0; t < frames; ++t) {
    const double tau = frames > 1 ? double(t) / (frames - 1) : 0.0;
    JointAngles q = zero_angles(model);
    for (int f = 0; f < 4; ++f) {
      const double g = flexion(tau, f * kFingerDelay);
      const synth::FingerJoints& F = hand.fingers[f];
      q.angles[F.mcp] = {top(F.mcp) * g, kSpread[f] * (1.0 - g)};
      q.angles[F.pip] = {top(F.pip) * g};
      q.angles[F.dip] = {top(F.dip) * g};
    }
    // Thumb (CMC angles about the palm's x, y, z: a slight twist, lift to the
    // palmar side, swing toward the fingers), MCP and IP flexion.
    const double g = flexion(tau, kThumbDelay);
    q.angles[hand.thumb_cmc] = {10 * kDeg * g, -45 * kDeg * g, 50 * kDeg * g};
    q.angles[hand.thumb_mcp] = {45 * kDeg * g};
    q.angles[hand.thumb_ip] = {60 * kDeg * g};
    // Palm: pronation/supination about its y axis (the forearm axis), 1.5 cycles,
    // and a smaller tilt about its x axis, one cycle; both zero at frame 0.
    const double pronation = 40 * kDeg * std::sin(2.0 * std::numbers::pi * 1.5 * tau);
    const double tilt = 15 * kDeg * std::sin(2.0 * std::numbers::pi * tau);
    q.root_rotation = so3::axis_angle(Vec3::UnitY(), pronation) * so3::axis_angle(Vec3::UnitX(), tilt);
    motion.push_back(clamp_to_ranges(model, std::move(q)));
  }
  return motion;
}

std::vector<JointAngles> random_motion(const Model& model, int frames, std::uint64_t seed) {
  check_frames(frames, "random");
  const auto ranges = joint_ranges(model);
  SplitMix64 rng(seed);
  std::vector<std::vector<SmoothSignal>> joint_signals;
  for (const auto& r : ranges) {
    std::vector<SmoothSignal> s;
    for (std::size_t d = 0; d < r.size(); ++d) s.emplace_back(rng);
    joint_signals.push_back(std::move(s));
  }
  std::vector<SmoothSignal> rotation, translation;
  for (int a = 0; a < 3; ++a) rotation.emplace_back(rng);
  for (int a = 0; a < 3; ++a) translation.emplace_back(rng);
  constexpr double kRootAngle = 0.5;         // rad about each palm axis
  constexpr double kRootTranslation = 0.02;  // m along each world axis

  std::vector<JointAngles> motion;
  motion.reserve(std::size_t(frames));
  for (int t = 0; t < frames; ++t) {
    JointAngles q = zero_angles(model);
    for (std::size_t j = 0; j < ranges.size(); ++j)
      for (std::size_t d = 0; d < ranges[j].size(); ++d) {
        const auto [lo, hi] = ranges[j][d];
        q.angles[j][d] = lo + (hi - lo) * 0.5 * (1.0 + joint_signals[j][d](t));
      }
    const Vec3 omega(rotation[0](t), rotation[1](t), rotation[2](t));
    q.root_rotation = so3::exp(kRootAngle * omega);
    q.root_center += kRootTranslation * Vec3(translation[0](t), translation[1](t), translation[2](t));
    motion.push_back(clamp_to_ranges(model, std::move(q)));  // rounding only
  }
  return motion;
}

}  // namespace kcgmm
