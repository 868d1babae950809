// Benchmarks of the EM parts: E-step with statistics, both M-steps, one iteration.
#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "fit/m_steps.hpp"

#include <kcgmm/core/benchmark.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/synth/hand.hpp>

#include <benchmark/benchmark.h>

using namespace kcgmm;

namespace {

const Model& hand() {
  static const Model m = resolve_model("hand");
  return m;
}

// N points spread over the hand's segments at its rest pose.
const PointSet& hand_points(int n) {
  static std::map<int, PointSet> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    it = cache.emplace(n, test_models::sample_pose(hand(), rest_pose(hand()), n / hand().num_segments(), 1)).first;
  }
  return it->second;
}

void BM_EStep(benchmark::State& state) {
  const PointSet& pts = hand_points(static_cast<int>(state.range(0)));
  const Pose pose = rest_pose(hand());
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(e_step(hand(), pts, pose, threads));
  state.counters["ns_per_pair"] =
      benchmark::Counter(static_cast<double>(pts.size()) * hand().num_segments(),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EStep)
    ->Args({10000, 1})
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// The same with the outlier component on (one more log-sum-exp term per point).
void BM_EStepOutlier(benchmark::State& state) {
  const PointSet& pts = hand_points(static_cast<int>(state.range(0)));
  const Pose pose = rest_pose(hand());
  const int threads = static_cast<int>(state.range(1));
  const OutlierComponent outlier{0.01, occupied_box_volume(pts)};
  for (auto _ : state) benchmark::DoNotOptimize(e_step(hand(), pts, pose, threads, outlier));
  state.counters["ns_per_pair"] =
      benchmark::Counter(static_cast<double>(pts.size()) * hand().num_segments(),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EStepOutlier)
    ->Args({10000, 1})
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

void BM_MStep(benchmark::State& state) {
  const PointSet& pts = hand_points(20000);
  Pose start = rest_pose(hand());
  for (auto& c : start.components) c.mu += Vec3(0.002, -0.001, 0.001);
  const SufficientStatistics st = e_step(hand(), pts, start, 1);
  EmOptions opt;
  const bool paper = state.range(0) == 1;
  for (auto _ : state) {
    Pose p = start;
    if (paper) {
      paper_m_step(hand(), st, p, opt);
    } else {
      gauss_newton_m_step(hand(), st, p, opt);
    }
    benchmark::DoNotOptimize(p);
  }
  state.SetLabel(paper ? "paper" : "default");
}
BENCHMARK(BM_MStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One EM iteration (default M-step, then E-step with statistics) of a plain
// Gaussian mixture: N points from 16 elongated blobs (kcgmm/core/benchmark.hpp).
void BM_EmIterationBlobs(benchmark::State& state) {
  static const BlobProblem p = make_blob_problem({100'000, 16, 1});
  EmBenchOptions o;
  o.iterations = 1;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(benchmark_em(p, o));
  state.SetLabel("N=100000 K=16: start E-step + one iteration (M-step, E-step)");
}
BENCHMARK(BM_EmIterationBlobs)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

// One hand frame as tracking sees it: frame 100 of the paper's wave at 0.5 cm
// voxels, EM warm-started from frame 99's true pose, default options.
void BM_HandFrame(benchmark::State& state) {
  static const std::vector<JointAngles> motion = wave_motion(hand());
  static const PointSet points = voxelize(hand(), forward_kinematics(hand(), motion[100]), 0.005).to_points();
  const Pose start = forward_kinematics(hand(), motion[99]);
  EmOptions o;
  o.threads = static_cast<int>(state.range(0));
  int iterations = 0;
  for (auto _ : state) {
    Pose pose = start;
    iterations = fit(hand(), points, pose, o).iterations;
    benchmark::DoNotOptimize(pose);
  }
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["em_iterations"] = iterations;
  state.counters["frames_per_s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_HandFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
