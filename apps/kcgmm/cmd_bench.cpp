// kcgmm bench: speed of EM on a plain Gaussian mixture (K elongated blobs, no
// joints) — the table of issue 5, or one configuration with `kcgmm bench em`.
#include "commands.hpp"
#include "vocabulary.hpp"

#include <kcgmm/core/benchmark.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/fit.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace {

struct BenchArgs {
  std::size_t points = 100'000;
  int components = 16;
  int iterations = 10;
  int threads = 0;
  int table_threads = 1;
  std::uint64_t seed = 1;
  std::string m_step = "default";
  std::string save;
  bool json = false;
  bool table_json = false;
};

double mib(std::size_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); }

// Writes points.npy and start.json (means, covariances, weights of the start) to `dir`,
// so that another program (scripts/bench-sklearn.py) can run EM on the same problem.
void save_problem(const std::string& dir, const kcgmm::BlobProblem& p) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw kcgmm::InputError(dir, "cannot create directory: " + ec.message());
  kcgmm::write_points_npy(dir + "/points.npy", p.points);
  nlohmann::json start;
  for (int i = 0; i < p.model.num_segments(); ++i) {
    const auto& c = p.start.components[i];
    const kcgmm::Mat3 Sigma = c.R * p.model.segments[i].lambda.asDiagonal() * c.R.transpose();
    start["means"].push_back({c.mu.x(), c.mu.y(), c.mu.z()});
    nlohmann::json rows;
    for (int r = 0; r < 3; ++r) rows.push_back({Sigma(r, 0), Sigma(r, 1), Sigma(r, 2)});
    start["covariances"].push_back(rows);
    start["weights"].push_back(c.pi);
  }
  const std::string path = dir + "/start.json";
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw kcgmm::InputError(path, "cannot open for writing");
  out << start.dump() << "\n";
  out.close();
  if (!out) throw kcgmm::InputError(path, "write failed");
}

void run_em(const BenchArgs& a) {
  kcgmm::EmBenchOptions options;
  options.iterations = a.iterations;
  options.threads = a.threads;
  options.m_step = kcgmm::parse_m_step(a.m_step);
  options.validate();
  const kcgmm::BlobProblem problem = kcgmm::make_blob_problem({a.points, a.components, a.seed});
  if (!a.save.empty()) save_problem(a.save, problem);
  const kcgmm::EmBenchResult r = kcgmm::benchmark_em(problem, options);
  if (a.json) {
    nlohmann::json j = nlohmann::json::parse(kcgmm::to_json(r));
    j["m_step"] = a.m_step;
    j["peak_rss_mib"] = mib(kcgmm::peak_resident_bytes());
    std::cout << j.dump() << "\n";
    return;
  }
  std::printf("EM on %zu points, %d blobs (no joints), %s M-step, %d thread(s), E-step %s\n", r.points, r.components,
              a.m_step.c_str(), r.threads, r.instruction_set.c_str());
  std::printf(
      "  %.3f ms per iteration (E-step + statistics %.3f ms, M-step %.3f ms), %.3f ns per (point, component); "
      "fastest iteration %.3f ms\n",
      r.ms_per_iteration, r.e_step_ms, r.m_step_ms, r.ns_per_pair, r.best_ms_per_iteration);
  std::printf("  log-likelihood %.6g -> %.6g over %d iterations; max centre error %.3g m; peak RSS %.1f MiB\n",
              r.log_likelihood_start, r.log_likelihood_end, r.iterations, r.max_center_error,
              mib(kcgmm::peak_resident_bytes()));
}

void run_table(const BenchArgs& a) {
  const kcgmm::MStep m_step = kcgmm::parse_m_step(a.m_step);
  nlohmann::json rows = nlohmann::json::array();
  auto run = [&](std::size_t N, int K, int threads) {
    kcgmm::EmBenchOptions o;
    o.threads = threads;
    o.m_step = m_step;
    // Enough iterations for ~30 M pairs per cell (at least 3, at most 100).
    o.iterations = static_cast<int>(std::clamp(3e7 / (static_cast<double>(N) * K), 3.0, 100.0));
    const kcgmm::BlobProblem problem = kcgmm::make_blob_problem({N, K, a.seed});
    return kcgmm::benchmark_em(problem, o);
  };
  if (!a.table_json)
    std::printf(
        "EM iteration (E-step + statistics + %s M-step), K blobs without joints, %d thread(s)\n"
        "%9s %4s %10s %10s %10s %10s %9s %12s\n",
        a.m_step.c_str(), a.table_threads, "N", "K", "ms/iter", "best ms", "E ms", "M ms", "ns/pair", "peak RSS MiB");
  std::string isa;
  for (std::size_t N : {1'000, 10'000, 100'000, 1'000'000}) {
    for (int K : {4, 8, 16, 32}) {
      const kcgmm::EmBenchResult r = run(N, K, a.table_threads);
      isa = r.instruction_set;
      const double rss = mib(kcgmm::peak_resident_bytes());
      nlohmann::json j = nlohmann::json::parse(kcgmm::to_json(r));
      j["peak_rss_mib"] = rss;
      rows.push_back(j);
      if (!a.table_json)
        std::printf("%9zu %4d %10.3f %10.3f %10.3f %10.3f %9.3f %12.1f\n", N, K, r.ms_per_iteration,
                    r.best_ms_per_iteration, r.e_step_ms, r.m_step_ms, r.ns_per_pair, rss);
    }
  }
  const kcgmm::EmBenchResult one = run(100'000, 16, 1), two = run(100'000, 16, 2);
  rows.push_back(nlohmann::json::parse(kcgmm::to_json(one)));
  rows.push_back(nlohmann::json::parse(kcgmm::to_json(two)));
  if (a.table_json) {
    std::cout << rows.dump() << "\n";
    return;
  }
  std::printf(
      "threads at N=100000, K=16, %d iterations: 1 thread %.3f ms (fastest %.3f), 2 threads %.3f ms (fastest %.3f) "
      "per iteration: %.2fx (fastest: %.2fx)\n",
      one.iterations, one.ms_per_iteration, one.best_ms_per_iteration, two.ms_per_iteration, two.best_ms_per_iteration,
      one.ms_per_iteration / two.ms_per_iteration, one.best_ms_per_iteration / two.best_ms_per_iteration);
  std::printf("E-step instruction set: %s; points take 12 bytes each (3 float32)\n", isa.c_str());
}

void add_bench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench",
      "Speed of EM on a plain Gaussian mixture (K elongated blobs, a model without joints). Without a "
      "subcommand: ms per iteration and ns per (point, component) for N = 1e3..1e6 x K = 4..32, 1 vs 2 threads, "
      "peak memory.");
  cmd->require_subcommand(0, 1);
  cmd->add_option("--threads", args->table_threads, "threads for the table")->capture_default_str();
  kcgmm::cli::add_m_step_option(cmd, args->m_step);
  cmd->add_option("--seed", args->seed, "seed of the blobs")->capture_default_str();
  cmd->add_flag("--json", args->table_json, "print the table as a JSON array instead");

  CLI::App* em = cmd->add_subcommand(
      "em",
      "Runs I EM iterations on N points drawn from K elongated blobs (deterministic seed) and prints "
      "ms per iteration (E-step + statistics + M-step) and ns per (point, component).");
  em->add_option("--points", args->points, "N, number of points (1..50000000)")->capture_default_str();
  em->add_option("--components", args->components, "K, number of blobs / components (1..1024)")->capture_default_str();
  em->add_option("--iterations", args->iterations, "EM iterations timed")->capture_default_str();
  em->add_option("--threads", args->threads, "threads for the E-step (0: all)")->capture_default_str();
  kcgmm::cli::add_m_step_option(em, args->m_step);
  em->add_option("--seed", args->seed, "seed of the blobs")->capture_default_str();
  em->add_option("--save", args->save,
                 "also write DIR/points.npy (N x 3 float32) and DIR/start.json (start means, covariances, weights)");
  em->add_flag("--json", args->json, "print one JSON object instead of text");
  em->callback([args] { run_em(*args); });
  cmd->callback([args, cmd] {
    if (cmd->get_subcommands().empty()) run_table(*args);
  });
}

}  // namespace

KCGMM_COMMAND(bench, add_bench);
