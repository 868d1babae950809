// export_poses: read a poses file, write one of the export formats.
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

namespace kcgmm {

ExportReport export_poses(const std::string& poses_path, ExportFormat format, const std::string& out,
                          const std::string& model, const ExportOptions& options) {
  options.validate();
  const PoseSequence sequence = read_pose_sequence(poses_path, model);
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
    case ExportFormat::gltf: write_gltf(out, sequence, options); break;
  }
  ExportReport report;
  report.out = out;
  report.format = format;
  report.model = sequence.model.name;
  report.frames = sequence.records.size();
  return report;
}

}  // namespace kcgmm
