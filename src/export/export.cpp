// export_poses: read a poses file, write one of the export formats.
#include "export/export_internal.hpp"
#include "export/lowpass.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/export/c3d.hpp>

#include <cmath>
#include <filesystem>

namespace kcgmm {

namespace {

bool needs_rate(ExportFormat format) {
  return format == ExportFormat::trc || format == ExportFormat::mot || format == ExportFormat::c3d ||
         format == ExportFormat::angles_csv || format == ExportFormat::poses;
}

// x with every step unwrapped to within ±180 of the previous finite value.
std::vector<double> unwrap_degrees(std::vector<double> x) {
  double previous = std::nan(""), offset = 0;
  for (double& v : x) {
    if (!std::isfinite(v)) continue;
    if (std::isfinite(previous)) offset -= 360.0 * std::round((v + offset - previous) / 360.0);
    v += offset;
    previous = v;
  }
  return x;
}

// Angles are unwrapped before filtering (a twist through ±180° is continuous)
// and wrapped back into (−180°, 180°] after; the pelvis translations (metres)
// never step by 180 and pass through unchanged by the unwrapping.
void lowpass_angles(AngleTable& t, const exporting::Butterworth& filter) {
  for (std::size_t k = 0; k < t.names.size(); ++k) {
    std::vector<double> x(t.values.size());
    for (std::size_t row = 0; row < x.size(); ++row) x[row] = t.values[row][k];
    const bool angle = !(t.opensim && t.names[k].rfind("pelvis_t", 0) == 0 && t.names[k].size() == 9);
    if (angle) x = unwrap_degrees(x);
    x = exporting::filtfilt_runs(filter, x);
    for (std::size_t row = 0; row < x.size(); ++row) {
      double v = x[row];
      if (angle && std::isfinite(v)) v = v - 360.0 * std::ceil((v - 180.0) / 360.0);
      t.values[row][k] = v;
    }
  }
}

std::size_t gaps(const Timeline& t) {
  std::size_t n = 0;
  for (int r : t.record) n += r < 0;
  return n;
}

}  // namespace

ExportReport export_poses(const std::string& poses_path, ExportFormat format, const std::string& out,
                          const std::string& model, const ExportOptions& options) {
  throw_if_invalid(options.validate());
  return export_sequence(read_pose_sequence(poses_path, model), format, out, options);
}

ExportReport export_sequence(const PoseSequence& sequence, ExportFormat format, const std::string& out,
                             const ExportOptions& given) {
  throw_if_invalid(given.validate());
  const bool lowpass = given.lowpass_hz > 0;
  if (lowpass && !needs_rate(format))
    throw OptionError(
        std::string("--lowpass filters trajectories and angles: formats trc, c3d, mot, angles-csv and poses, not ") +
        to_string(format));
  const bool skeleton = format == ExportFormat::bvh || format == ExportFormat::gltf;
  if (!skeleton && (given.bone_names != BoneNames::kcgmm || given.rest != RestPose::automatic))
    throw OptionError(std::string("--bone-names and --rest shape the skeleton: formats bvh and gltf, not ") +
                      to_string(format));
  const std::string& poses_path = sequence.file;
  ExportOptions options = given;
  ExportReport report;
  const std::string name = std::filesystem::path(out).filename().string();
  if (needs_rate(format)) {
    const Timeline timeline = make_timeline(sequence, options.frame_rate);
    options.frame_rate = timeline.rate;
    report.gaps = gaps(timeline);
    std::optional<exporting::Butterworth> filter;
    if (lowpass) filter = exporting::design_lowpass(options.lowpass_hz, timeline.rate, options.lowpass_order);
    if (format == ExportFormat::poses) {
      const std::string description = "zero-lag Butterworth low-pass, " + io::format_double(options.lowpass_hz) +
                                      " Hz, order " + std::to_string(options.lowpass_order);
      io::write_atomically(
          out, [&](std::ostream& s) { exporting::write_poses_text(s, sequence, timeline, filter, description); });
    } else if (format == ExportFormat::trc || format == ExportFormat::c3d) {
      MarkerTrajectories markers = marker_trajectories(sequence, timeline);
      if (filter) {
        exporting::lowpass_markers(markers, *filter);
        if (format == ExportFormat::c3d) exporting::lowpass_segments(markers, *filter);
      }
      if (format == ExportFormat::trc) {
        const std::string text = trc_text(markers, name, options);
        io::write_atomically(out, [&](std::ostream& s) { s << text; });
      } else {
        write_c3d(out, markers, options);
      }
    } else {
      AngleTable angles = angle_table(sequence, timeline);
      if (filter) lowpass_angles(angles, *filter);
      const std::string text =
          format == ExportFormat::mot ? mot_text(angles, name, poses_path) : angles_csv_text(angles);
      io::write_atomically(out, [&](std::ostream& s) { s << text; });
    }
  } else {
    // BVH, glTF, CSV: the records' rate when they carry "time", else 60 Hz.
    if (options.frame_rate <= 0) {
      try {
        options.frame_rate = make_timeline(sequence, 0).rate;
      } catch (const InputError&) {
        options.frame_rate = exporting::kDefaultFrameRate;
      }
    }
    switch (format) {
      case ExportFormat::bvh: {
        const std::string text = bvh_text(sequence, options);
        io::write_atomically(out, [&](std::ostream& s) { s << text; });
        break;
      }
      case ExportFormat::csv: {
        const std::string text = csv_text(sequence);
        io::write_atomically(out, [&](std::ostream& s) { s << text; });
        break;
      }
      case ExportFormat::gltf:
        write_gltf(out, sequence, options);
        break;
      default:
        break;
    }
  }
  report.out = out;
  report.format = format;
  report.model = sequence.model.name;
  report.frames = sequence.records.size();
  report.frame_rate = options.frame_rate;
  return report;
}

}  // namespace kcgmm
