// TRC export: marker trajectories as OpenSim's TRCFileAdapter reads them
// (layout in export.hpp).
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>

#include <cmath>
#include <sstream>

namespace kcgmm {

std::string trc_text(const MarkerTrajectories& markers, const std::string& file_name, const ExportOptions& options) {
  throw_if_invalid(options.validate());
  const Timeline& t = markers.timeline;
  const Mat3 axes = options.y_up ? kcgmm_to_opensim() : Mat3::Identity();
  const double scale = options.millimetres ? 1000.0 : 1.0;
  const std::string rate = io::format_double(t.rate);
  const std::size_t n = markers.names.size();
  std::ostringstream out;
  out << "PathFileType\t4\t(X/Y/Z)\t" << file_name << '\n';
  out << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  out << rate << '\t' << rate << '\t' << t.rows() << '\t' << n << '\t' << (options.millimetres ? "mm" : "m") << '\t'
      << rate << '\t' << 1 << '\t' << t.rows() << '\n';
  out << "Frame#\tTime";
  for (const std::string& name : markers.names) out << '\t' << name << "\t\t";
  out << "\n\t";
  for (std::size_t k = 1; k <= n; ++k) out << "\tX" << k << "\tY" << k << "\tZ" << k;
  out << "\n\n";
  for (std::size_t row = 0; row < t.rows(); ++row) {
    out << row + 1 << '\t' << io::format_double(t.time(row));
    for (const Vec3& p : markers.positions[row]) {
      if (!p.allFinite()) {
        out << "\t\t\t";  // a gap: three empty cells
        continue;
      }
      const Vec3 q = scale * (axes * p);
      for (int a = 0; a < 3; ++a) out << '\t' << io::format_double(q[a]);
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace kcgmm
