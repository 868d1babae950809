// kcgmm/core/benchmark.hpp: blob problems and the timed EM loop behind `kcgmm bench`.
#include "fit/e_step.hpp"
#include "fit/fast_exp.hpp"
#include "fit/m_steps.hpp"

#include <kcgmm/core/benchmark.hpp>
#include <kcgmm/core/error.hpp>

#include <omp.h>
#include <sys/resource.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>

namespace kcgmm {

void BlobOptions::validate() const {
  if (points < 1 || points > 50'000'000)
    throw OptionError("points must be in 1..50000000 (got " + std::to_string(points) + ")");
  if (components < 1 || components > 1024)
    throw OptionError("components must be in 1..1024 (got " + std::to_string(components) + ")");
}

void EmBenchOptions::validate() const {
  if (iterations < 1 || iterations > 100'000)
    throw OptionError("iterations must be in 1..100000 (got " + std::to_string(iterations) + ")");
  if (threads < 0 || threads > 1024)
    throw OptionError("threads must be in 0..1024 (got " + std::to_string(threads) + ")");
}

namespace {

Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

}  // namespace

BlobProblem make_blob_problem(const BlobOptions& options) {
  options.validate();
  const int K = options.components;
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> gauss;

  BlobProblem p;
  p.model.name = "blobs" + std::to_string(K);
  // Centres in a cube whose volume grows with K, so blobs stay about as crowded.
  const double side = 0.4 * std::cbrt(static_cast<double>(K));
  for (int i = 0; i < K; ++i) {
    Segment s;
    s.name = "blob" + std::to_string(i);
    s.shape.type = ShapeType::cylinder;
    s.shape.axis = 2;
    const double radius = 0.01 + 0.02 * uniform(rng), half_length = 0.05 + 0.10 * uniform(rng);
    s.shape.half_extents = Vec3(radius, radius, half_length);
    s.lambda = s.shape.second_moments();
    p.model.segments.push_back(s);
    ComponentState c;
    c.mu = side * Vec3(uniform(rng), uniform(rng), uniform(rng));
    c.R = random_rotation(rng);
    c.pi = 1.0 / K;
    p.truth.components.push_back(c);
    p.model.rest_centers.push_back(c.mu);
  }
  p.model.root = 0;
  p.model.compute_tree();  // K roots: no joints

  const std::size_t N = options.points;
  p.points.reserve(N);
  p.points.source =
      "blobs(N=" + std::to_string(N) + ", K=" + std::to_string(K) + ", seed=" + std::to_string(options.seed) + ")";
  for (int i = 0; i < K; ++i) {
    const auto& c = p.truth.components[i];
    const Vec3 sd = p.model.segments[i].lambda.cwiseSqrt();
    const std::size_t n = N / K + (static_cast<std::size_t>(i) < N % K ? 1 : 0);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 y = c.mu + c.R * sd.cwiseProduct(Vec3(gauss(rng), gauss(rng), gauss(rng)));
      p.points.push_back(float(y.x()), float(y.y()), float(y.z()));
    }
  }

  p.start = p.truth;
  for (auto& c : p.start.components) {
    c.mu += 0.01 * Vec3(gauss(rng), gauss(rng), gauss(rng));
    c.R = c.R * so3::exp((6.0 * M_PI / 180.0) * Vec3(gauss(rng), gauss(rng), gauss(rng)) / std::sqrt(3.0));
    c.pi = 1.0 / K;
  }
  return p;
}

EmBenchResult benchmark_em(const BlobProblem& problem, const EmBenchOptions& options) {
  options.validate();
  using clock = std::chrono::steady_clock;
  const Model& model = problem.model;
  EmOptions em;
  em.m_step = options.m_step;
  em.threads = options.threads;
  if (const std::string why = em.validate(); !why.empty()) throw OptionError("EM options: " + why);

  EmBenchResult r;
  r.points = problem.points.size();
  r.components = model.num_segments();
  r.iterations = options.iterations;
  r.threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  r.instruction_set = e_step_instruction_set();

  Pose pose = problem.start;
  EmWorkspace workspace(model);  // as a fit keeps it: built once, reused every iteration
  SufficientStatistics stats = e_step(model, problem.points, pose, options.threads);
  r.log_likelihood_start = stats.log_likelihood;
  double e_seconds = 0, m_seconds = 0, best = std::numeric_limits<double>::infinity();
  for (int it = 0; it < options.iterations; ++it) {
    const auto t0 = clock::now();
    if (options.m_step == MStep::paper) {
      paper_m_step(model, stats, pose, em, workspace);
    } else {
      gauss_newton_m_step(model, stats, pose, em, nullptr, workspace);
    }
    const auto t1 = clock::now();
    stats = e_step(model, problem.points, pose, options.threads);
    const auto t2 = clock::now();
    m_seconds += std::chrono::duration<double>(t1 - t0).count();
    e_seconds += std::chrono::duration<double>(t2 - t1).count();
    best = std::min(best, std::chrono::duration<double>(t2 - t0).count());
  }
  r.log_likelihood_end = stats.log_likelihood;
  r.e_step_ms = 1e3 * e_seconds / options.iterations;
  r.m_step_ms = 1e3 * m_seconds / options.iterations;
  r.ms_per_iteration = r.e_step_ms + r.m_step_ms;
  r.best_ms_per_iteration = 1e3 * best;
  r.ns_per_pair = 1e6 * r.ms_per_iteration / (static_cast<double>(r.points) * r.components);
  for (int i = 0; i < r.components; ++i)
    r.max_center_error = std::max(r.max_center_error, (pose.components[i].mu - problem.truth.components[i].mu).norm());
  return r;
}

std::string to_json(const EmBenchResult& r) {
  nlohmann::json j;
  j["points"] = r.points;
  j["components"] = r.components;
  j["iterations"] = r.iterations;
  j["threads"] = r.threads;
  j["instruction_set"] = r.instruction_set;
  j["ms_per_iteration"] = r.ms_per_iteration;
  j["best_ms_per_iteration"] = r.best_ms_per_iteration;
  j["e_step_ms"] = r.e_step_ms;
  j["m_step_ms"] = r.m_step_ms;
  j["ns_per_pair"] = r.ns_per_pair;
  j["log_likelihood_start"] = r.log_likelihood_start;
  j["log_likelihood_end"] = r.log_likelihood_end;
  j["max_center_error"] = r.max_center_error;
  return j.dump();
}

void write_points_npy(const std::string& path, const PointSet& points) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path, "cannot open for writing");
  std::string header =
      "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(points.size()) + ", 3), }";
  // Magic, version 1.0, header length; header padded with spaces to a multiple of 64 with '\n'.
  const std::size_t preamble = 10;
  header.append(64 - (preamble + header.size() + 1) % 64, ' ');
  header += '\n';
  const std::uint16_t length = static_cast<std::uint16_t>(header.size());
  out.write("\x93NUMPY\x01\x00", 8);
  const char len[2] = {static_cast<char>(length & 0xff), static_cast<char>(length >> 8)};
  out.write(len, 2);
  out << header;
  std::vector<float> row(3 * points.size());
  for (std::size_t n = 0; n < points.size(); ++n) {
    row[3 * n] = points.x[n];
    row[3 * n + 1] = points.y[n];
    row[3 * n + 2] = points.z[n];
  }
  out.write(reinterpret_cast<const char*>(row.data()), static_cast<std::streamsize>(row.size() * sizeof(float)));
  out.close();
  if (!out) throw InputError(path, "write failed");
}

std::size_t peak_resident_bytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<std::size_t>(usage.ru_maxrss) * 1024;  // Linux: kilobytes
}

}  // namespace kcgmm
