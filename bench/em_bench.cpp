// Benchmarks of the EM parts: E-step with statistics, both M-steps, one iteration.
#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "fit/m_steps.hpp"

#include <kcgmm/model_file.hpp>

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
  state.counters["ns_per_pair"] = benchmark::Counter(
      static_cast<double>(pts.size()) * hand().num_segments(), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EStep)->Args({10000, 1})->Args({100000, 1})->Args({100000, 2})->Unit(benchmark::kMicrosecond);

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

}  // namespace

BENCHMARK_MAIN();
