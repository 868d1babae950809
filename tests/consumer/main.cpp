// A consumer of kcgmm::core only: load a model, sample points from its mixture
// at a known pose, fit from a perturbed start, and check that the estimate
// returns to the known pose; .vdb frames are not core's (a clear error).
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/fit.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer MODEL.yaml\n");
    return 2;
  }
  const kcgmm::Model model = kcgmm::load_model(argv[1]);
  const kcgmm::Pose truth = kcgmm::forward_kinematics(model, kcgmm::zero_angles(model));

  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  kcgmm::PointSet points;
  for (int s = 0; s < model.num_segments(); ++s) {
    const auto& c = truth.components[s];
    for (int n = 0; n < 400; ++n) {
      const kcgmm::Vec3 z(normal(rng), normal(rng), normal(rng));
      const kcgmm::Vec3 p = c.mu + c.R * model.segments[s].lambda.cwiseSqrt().cwiseProduct(z);
      points.push_back(float(p.x()), float(p.y()), float(p.z()));
    }
  }
  kcgmm::Pose pose = truth;
  for (auto& c : pose.components) c.mu += kcgmm::Vec3(0.004, -0.003, 0.002);
  const kcgmm::EmReport report = kcgmm::fit(model, points, pose);
  double worst = 0;
  for (int s = 0; s < model.num_segments(); ++s)
    worst = std::max(worst, (pose.components[s].mu - truth.components[s].mu).norm());
  std::printf("segments %d, points %zu, EM iterations %d, objective %.3f, worst centre error %.2f mm\n",
              model.num_segments(), points.size(), report.iterations, report.objective, 1000 * worst);
  if (!std::isfinite(report.objective) || report.iterations < 1 || !(worst < 0.003)) {
    std::fprintf(stderr, "consumer: the fit did not return to the sampled pose\n");
    return 1;
  }
  try {
    kcgmm::read_frame("frame.vdb");
    std::fprintf(stderr, "consumer: a .vdb frame was read without kcgmm::vdb\n");
    return 1;
  } catch (const kcgmm::InputError& e) {
    if (std::string(e.what()).find("kcgmm::vdb") == std::string::npos) {
      std::fprintf(stderr, "consumer: unexpected message: %s\n", e.what());
      return 1;
    }
    std::printf("without kcgmm::vdb: %s\n", e.what());
  }
  std::printf("consumer: ok\n");
  return 0;
}
