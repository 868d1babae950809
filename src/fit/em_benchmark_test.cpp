#include <kcgmm/core/benchmark.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace kcgmm;

TEST(BlobProblem, SameSeedSamePointsOtherSeedOtherPoints) {
  const BlobProblem a = make_blob_problem({1000, 4, 7}), b = make_blob_problem({1000, 4, 7});
  const BlobProblem c = make_blob_problem({1000, 4, 8});
  ASSERT_EQ(a.points.size(), 1000u);
  EXPECT_EQ(a.points.x, b.points.x);
  EXPECT_EQ(a.points.z, b.points.z);
  EXPECT_NE(a.points.x, c.points.x);
  EXPECT_EQ(a.model.num_segments(), 4);
  EXPECT_EQ(a.model.num_joints(), 0);
}

TEST(BlobProblem, PointsFollowEachBlobsMeanAndCovariance) {
  // Blob i's points are the i-th run of N/K; their sample moments match μ_i and R Λ Rᵀ.
  const BlobProblem p = make_blob_problem({40000, 4, 3});
  for (int i = 0; i < 4; ++i) {
    Vec3 mean = Vec3::Zero();
    Mat3 second = Mat3::Zero();
    for (std::size_t n = 10000u * i; n < 10000u * (i + 1); ++n) {
      const Vec3 y(p.points.x[n], p.points.y[n], p.points.z[n]);
      mean += y / 10000.0;
      second += y * y.transpose() / 10000.0;
    }
    const auto& c = p.truth.components[i];
    const Mat3 cov = second - mean * mean.transpose();
    const Mat3 Sigma = c.R * p.model.segments[i].lambda.asDiagonal() * c.R.transpose();
    EXPECT_LT((mean - c.mu).norm(), 5 * std::sqrt(Sigma.trace() / 10000.0)) << "blob " << i;
    EXPECT_LT((cov - Sigma).norm(), 0.05 * Sigma.norm()) << "blob " << i;
    // Elongated: the long axis at least 5/3 of the short one in standard deviation.
    const Vec3 l = p.model.segments[i].lambda;
    EXPECT_GT(l.maxCoeff(), (25.0 / 9.0) * l.minCoeff());
  }
}

TEST(EmBenchmark, EmFromThePerturbedStartRecoversTheBlobsAndRaisesTheLikelihood) {
  const BlobProblem p = make_blob_problem({20000, 8, 1});
  double start_error = 0;
  for (int i = 0; i < 8; ++i)
    start_error = std::max(start_error, (p.start.components[i].mu - p.truth.components[i].mu).norm());
  EXPECT_GT(start_error, 0.005);
  // The best any estimator can do: each blob's own points' mean (N/K consecutive points).
  double oracle_error = 0;
  for (int i = 0; i < 8; ++i) {
    Vec3 mean = Vec3::Zero();
    for (std::size_t n = 2500u * i; n < 2500u * (i + 1); ++n) mean += Vec3(p.points.x[n], p.points.y[n], p.points.z[n]);
    oracle_error = std::max(oracle_error, (mean / 2500.0 - p.truth.components[i].mu).norm());
  }
  for (MStep m : {MStep::gauss_newton, MStep::paper}) {
    EmBenchOptions o;
    o.iterations = 15;
    o.threads = 1;
    o.m_step = m;
    const EmBenchResult r = benchmark_em(p, o);
    EXPECT_GT(r.log_likelihood_end, r.log_likelihood_start) << to_string(m);
    EXPECT_LT(r.max_center_error, oracle_error + 0.001) << to_string(m) << ", start error " << start_error;
    EXPECT_EQ(r.points, 20000u);
    EXPECT_EQ(r.components, 8);
    EXPECT_GT(r.best_ms_per_iteration, 0);
    EXPECT_LE(r.best_ms_per_iteration, r.ms_per_iteration * (1 + 1e-12));  // the fastest is at most the mean
    EXPECT_NEAR(r.ns_per_pair, 1e6 * r.ms_per_iteration / (20000.0 * 8), 1e-9 * r.ns_per_pair);
  }
}

TEST(EmBenchmark, ResultDoesNotDependOnThreadCount) {
  const BlobProblem p = make_blob_problem({30000, 4, 2});
  EmBenchOptions one, two;
  one.iterations = two.iterations = 3;
  one.threads = 1;
  two.threads = 2;
  EXPECT_EQ(benchmark_em(p, one).log_likelihood_end, benchmark_em(p, two).log_likelihood_end);
}

TEST(EmBenchmark, OptionsOutOfRangeAreRejectedBeforeAllocating) {
  EXPECT_THROW(make_blob_problem({0, 4, 1}), OptionError);
  EXPECT_THROW(make_blob_problem({100'000'000'000, 4, 1}), OptionError);
  EXPECT_THROW(make_blob_problem({100, 0, 1}), OptionError);
  EXPECT_THROW(make_blob_problem({100, 5000, 1}), OptionError);
  const BlobProblem p = make_blob_problem({100, 2, 1});
  EmBenchOptions o;
  o.iterations = 0;
  EXPECT_THROW(benchmark_em(p, o), OptionError);
  o.iterations = 1;
  o.threads = -1;
  EXPECT_THROW(benchmark_em(p, o), OptionError);
}

TEST(EmBenchmark, WrittenNpyReadsBackAsTheSamePoints) {
  const BlobProblem p = make_blob_problem({777, 3, 5});
  const auto path = std::filesystem::temp_directory_path() / "kcgmm_em_benchmark_test_points.npy";
  write_points_npy(path.string(), p.points);
  const PointSet back = read_frame(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), p.points.size());
  EXPECT_EQ(back.x, p.points.x);
  EXPECT_EQ(back.y, p.points.y);
  EXPECT_EQ(back.z, p.points.z);
}
