// Writes a synthetic tracked sequence for the report and render tests and for
// measuring the report at scale: the model moved through its joint ranges by
// forward kinematics (the truth), voxelised frame by frame (binvox), and a
// perturbed "estimate" with tracker diagnostics, a lost stretch and warnings.
//
//   kcgmm-report-fixture --model body --frames 3000 --voxel 0.015 --out /tmp/seq
//
// writes /tmp/seq/frames/NNNNNN.binvox, /tmp/seq/truth.jsonl, /tmp/seq/poses.jsonl.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include "report/report_testing.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

namespace {

using namespace kcgmm;

using report::testing::motion;
using report::testing::voxelize;

double model_size(const Model& model) {
  double size = 0;
  for (const Segment& s : model.segments) size = std::max(size, s.shape.half_extents.maxCoeff());
  return size;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Synthetic tracked sequence (truth, estimate, binvox frames) for the report tests."};
  std::string model_name = "body", out;
  int frames = 60, lost_from = -1, lost_to = -1, empty_frame = -1;
  double voxel = 0.02, noise_deg = 3, noise_m = -1;
  unsigned seed = 1;
  app.add_option("--model", model_name, "Built-in model or model file")->capture_default_str();
  app.add_option("--frames", frames, "Number of frames")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--voxel", voxel, "Voxel size (m)")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--noise-deg", noise_deg, "Estimate: joint angle noise (degrees, std. dev.)")->capture_default_str();
  app.add_option("--noise-m", noise_m,
                 "Estimate: root position noise (m, std. dev.; default 2 % of the largest segment)");
  app.add_option("--lost-from", lost_from, "Estimate: first frame of a lost stretch (root 0.25 m off)");
  app.add_option("--lost-to", lost_to, "Estimate: frame after the lost stretch");
  app.add_option("--empty", empty_frame, "A frame with no voxels (the estimate carries the pose forward)");
  app.add_option("--seed", seed, "Random seed")->capture_default_str();
  app.add_option("--out", out, "Output directory")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    const Model model = resolve_model(model_name);
    if (noise_m < 0) noise_m = 0.02 * model_size(model);
    std::filesystem::create_directories(std::filesystem::path(out) / "frames");
    PoseWriter truth_out((std::filesystem::path(out) / "truth.jsonl").string());
    PoseWriter estimate_out((std::filesystem::path(out) / "poses.jsonl").string());
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0, 1);
    std::size_t voxels_total = 0;
    Pose previous;
    for (int t = 0; t < frames; ++t) {
      const JointAngles q = motion(model, t);
      const Pose truth = forward_kinematics(model, q);
      char name[64];
      std::snprintf(name, sizeof name, "%06d.binvox", t);
      const std::string frame_path = (std::filesystem::path(out) / "frames" / name).string();
      VoxelGrid grid = voxelize(model, truth, voxel);
      if (t == empty_frame) std::fill(grid.occupied.begin(), grid.occupied.end(), 0);
      const std::size_t occupied = std::size_t(std::count(grid.occupied.begin(), grid.occupied.end(), 1));
      voxels_total += occupied;
      write_binvox(frame_path, grid);

      JointAngles e = q;
      for (auto& angles : e.angles)
        for (double& a : angles) a += noise_deg * M_PI / 180 * gauss(rng);
      e.root_center += noise_m * Vec3(gauss(rng), gauss(rng), gauss(rng));
      e.root_rotation = e.root_rotation * so3::exp(noise_deg * M_PI / 180 * Vec3(gauss(rng), gauss(rng), gauss(rng)));
      const bool lost = t >= lost_from && t < lost_to;
      if (lost) e.root_center += Vec3(0.25, 0, 0);
      Pose estimate = forward_kinematics(model, e);
      if (t == empty_frame && t > 0) estimate = previous;
      previous = estimate;

      PoseRecord truth_record = make_record(model, truth, t);
      truth_record.weights.clear();
      truth_out.write(truth_record);
      PoseRecord r = make_record(model, estimate, t);
      r.iterations = 6 + (t * 7) % 11;
      r.converged = t % 97 != 13;
      if (!*r.converged) r.warnings.push_back("EM stopped at 100 iterations without converging");
      if (lost) r.warnings.push_back("objective fell by more than 20 % from the previous frame");
      r.seconds = 0.002 + 1e-7 * double(occupied) + 0.0005 * (t % 5);
      r.objective = -3.1 * double(occupied) + 40 * std::sin(0.1 * t);
      r.points = long(occupied);
      r.empty = occupied == 0;
      if (r.empty) r.warnings.push_back("no voxels: previous pose carried forward");
      r.source = frame_path;
      estimate_out.write(r);
    }
    std::printf("%d frames, %.0f voxels per frame on average, in %s\n", frames, double(voxels_total) / frames,
                out.c_str());
  } catch (const kcgmm::Error& e) {
    std::fprintf(stderr, "kcgmm-report-fixture: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
