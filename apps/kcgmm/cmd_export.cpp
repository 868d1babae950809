// kcgmm export: a poses file as BVH, CSV, glTF, TRC, MOT, C3D, angles or low-passed poses (docs/export.md).
#include "commands.hpp"
#include "read_options.hpp"
#include "vocabulary.hpp"

#include <kcgmm/export/export.hpp>

#include <cstdio>
#include <memory>

namespace kcgmm::cli {

namespace {

struct ExportArgs {
  std::string poses, to, out, model;
  ExportOptions options;
  std::string units = "m";
  std::string bone_names = "kcgmm", rest = "auto";
  std::string up = "y";
  bool quiet = false, force = false;
};

void run_export(const ExportArgs& a) {
  ExportOptions options = a.options;
  options.y_up = a.up == "y";
  refuse_output_over_input(a.out, a.poses);
  std::error_code ec;
  if (!a.force && std::filesystem::is_regular_file(a.out, ec))
    throw InputError(a.out, "exists: pass --force to overwrite it");
  options.millimetres = a.units == "mm";
  options.bone_names = parse_bone_names(a.bone_names);
  options.rest = parse_rest_pose(a.rest);
  const ExportReport report = export_poses(a.poses, parse_export_format(a.to), a.out, a.model, options);
  if (!a.quiet) {
    std::fprintf(stderr, "%zu frames of model '%s' at %.6g Hz -> %s (%s)", report.frames, report.model.c_str(),
                 report.frame_rate, report.out.c_str(), to_string(report.format));
    if (report.gaps) std::fprintf(stderr, ", %zu frames without a measured pose left empty", report.gaps);
    std::fprintf(stderr, "\n");
  }
}

void add_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Convert a poses file (kcgmm.pose/1 JSON lines: kcgmm track output or a truth.jsonl) to another format.\n"
      "  bvh:  the model's joint tree as a BVH skeleton (ROOT at the root segment's centre, a JOINT at every\n"
      "        model joint, End Sites at the sites), channels Zrotation Yrotation Xrotation; metres, Y-up;\n"
      "        a body in a T-pose rest, facing +Z; --bone-names mixamo|unity names it for retargeting.\n"
      "  csv:  one row per frame: <point>_x,_y,_z (m) of every joint and site, <joint>_<angle> (degrees),\n"
      "        iterations and objective when present.\n"
      "  gltf: the fitted ellipsoids (--sigma x sqrt(Lambda)) and the skeleton as nodes, animated at --fps;\n"
      "        an --out ending in .glb is binary glTF, otherwise .gltf with the buffer embedded.\n"
      "  trc:  OpenSim markers (every joint and site), Y-up OpenSim ground axes (X = the body's rest facing\n"
      "        direction) unless --up z, --units m or mm.\n"
      "  mot:  OpenSim joint angles (degrees; body model: hip_flexion_r, knee_angle_r, ... ISB-style Cardan\n"
      "        angles, see docs/export.md), with a time column.\n"
      "  angles-csv: the same angles as CSV (frame,time,...; empty cells where a frame has no pose).\n"
      "  c3d:  C3D markers (Intel, float, POINT group) and segment poses (ROTATION group), kcgmm's Z-up axes,\n"
      "        --units m or mm.\n"
      "  poses: kcgmm.pose/1 JSON lines again, each record with its \"time\"; with --lowpass its joints and\n"
      "        segments filtered (\"filter\" says how), for eval, report, render and the other formats.\n"
      "trc, mot, c3d, angles-csv and poses need the capture rate: the records' \"time\" (track/pipeline --fps,\n"
      "synth) or --fps. --lowpass HZ filters their trajectories/angles (zero-lag Butterworth, cutoff corrected\n"
      "for the two passes, gaps kept). Units: metres and degrees. See docs/export.md.");
  cmd->add_option("--poses", args->poses, "poses file (JSON lines)")->required();
  cmd->add_option("--to", args->to, "output format: bvh, csv, gltf, trc, mot, c3d, angles-csv or poses")
      ->required()
      ->check(CLI::IsMember({"bvh", "csv", "gltf", "trc", "mot", "c3d", "angles-csv", "poses"}));
  cmd->add_option("--out", args->out, "output file (an existing file is refused unless --force)")->required();
  cmd->add_flag("--force", args->force, "overwrite an existing --out file");
  cmd->add_option("--model", args->model,
                  "built-in model name or model file (default: the poses file's \"model\" field)");
  cmd->add_option("--fps", args->options.frame_rate,
                  "capture rate (Hz), overriding the records' \"time\" (0: from \"time\"; BVH/glTF/CSV then fall "
                  "back to 60)")
      ->capture_default_str();
  cmd->add_option("--units", args->units, "trc, c3d: length unit, m or mm")
      ->check(CLI::IsMember({"m", "mm"}))
      ->capture_default_str();
  cmd->add_option("--lowpass", args->options.lowpass_hz,
                  "trc, c3d, mot, angles-csv, poses: zero-lag Butterworth low-pass cutoff (Hz; 0: off)")
      ->capture_default_str();
  cmd->add_option("--lowpass-order", args->options.lowpass_order, "order of the low-pass (per pass)")
      ->capture_default_str();
  deprecated_alias(cmd, "--sigmas",
                   cmd->add_option("--sigma", args->options.ellipsoid_sigmas,
                                   "glTF ellipsoid semi-axes in standard deviations of each segment (x sqrt(Lambda))")
                       ->capture_default_str());
  cmd->add_option("--bone-names", args->bone_names,
                  "bvh, gltf: skeleton bone names: kcgmm (the model's joints), mixamo (mixamorig:Hips, "
                  "mixamorig:LeftArm, ...) or unity (HumanBodyBones: Hips, LeftUpperArm, ...); mixamo and unity "
                  "need a humanoid body model (body, body19)")
      ->check(CLI::IsMember({"kcgmm", "mixamo", "unity"}))
      ->capture_default_str();
  cmd->add_option("--rest", args->rest,
                  "bvh, gltf: the skeleton's rest pose: auto (T-pose for a humanoid body, else the model's rest), "
                  "tpose (arms horizontal, legs straight) or model (the model's rest pose)")
      ->check(CLI::IsMember({"auto", "tpose", "model"}))
      ->capture_default_str();
  deprecated_flag(cmd, "--z-up",
                  cmd->add_option("--up", args->up,
                                  "BVH/glTF/TRC: the written file's up axis: y (the formats' usual axes) or z "
                                  "(kcgmm's own axes)")
                      ->check(CLI::IsMember({"y", "z"}))
                      ->capture_default_str(),
                  "z");
  cmd->add_flag("--quiet,-q", args->quiet, "no summary on stderr");
  cmd->callback([args] { run_export(*args); });
}

}  // namespace

KCGMM_COMMAND(export, add_export);

}  // namespace kcgmm::cli
