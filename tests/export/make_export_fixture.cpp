// Fixture for bvh_three_test.mjs: a random motion of a model as a poses file,
// and what the exported skeleton must contain, from the model itself.
//   kcgmm-export-fixture MODEL FRAMES SEED OUTDIR
// writes OUTDIR/poses.jsonl (kcgmm.pose/1 lines) and OUTDIR/model.json
// {"name", "root", "segments": [...], "joints": [...], "sites": [...], "frames"}.
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/synth/hand.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: kcgmm-export-fixture MODEL FRAMES SEED OUTDIR\n");
    return 2;
  }
  try {
    const kcgmm::Model model = kcgmm::resolve_model(argv[1]);
    const int frames = std::stoi(argv[2]);
    const std::string dir = argv[4];
    std::filesystem::create_directories(dir);
    std::ofstream poses(dir + "/poses.jsonl", std::ios::trunc);
    const auto motion = kcgmm::random_motion(model, frames, std::stoull(argv[3]));
    for (int f = 0; f < frames; ++f)
      poses << kcgmm::to_json_line(kcgmm::make_record(model, kcgmm::forward_kinematics(model, motion[f]), f)) << '\n';
    auto list = [](const auto& items) {
      std::string s = "[";
      for (const auto& item : items) s += (s.size() > 1 ? ", \"" : "\"") + item.name + "\"";
      return s + "]";
    };
    std::ofstream info(dir + "/model.json", std::ios::trunc);
    info << "{\"name\": \"" << model.name << "\", \"root\": \"" << model.segments[model.root].name
         << "\", \"segments\": " << list(model.segments) << ", \"joints\": " << list(model.joints)
         << ", \"sites\": " << list(model.sites) << ", \"frames\": " << frames << "}\n";
    if (!poses || !info) throw std::runtime_error("cannot write into " + dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kcgmm-export-fixture: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
