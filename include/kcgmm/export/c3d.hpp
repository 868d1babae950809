// C3D (www.c3d.org, "The C3D File Format User Guide"): kcgmm writes and reads
// the subset a marker file needs. No C3D library is packaged for Debian 12.
//
// What write_c3d writes, in 512-byte blocks, little-endian ("Intel", processor
// type 84), float data:
//   block 1       header: byte 0 = 2 (first parameter block), byte 1 = 0x50,
//                 int16 at 2 = points, at 4 = 0 analog channels, at 6 = first
//                 frame (1), at 8 = last frame, at 10 = max interpolation gap
//                 (0), float32 at 12 = POINT:SCALE, int16 at 16 = DATA_START,
//                 at 18 = 0 analog samples per frame, float32 at 20 = frame rate.
//   block 2..     parameters: bytes 0x01 0x50, number of parameter blocks,
//                 84; then groups and parameters, each with the int16 offset to
//                 the next entry (0 after the last). Groups:
//                   POINT: USED (int16), FRAMES (int16, unsigned above 32767),
//                          DATA_START (int16), SCALE (float, −1: float data),
//                          RATE (float, Hz), UNITS (char, "m" or "mm"),
//                          LABELS and DESCRIPTIONS (char, 32 × USED)
//                   ANALOG: USED (0), RATE (= the frame rate)
//                   TRIAL: ACTUAL_START_FIELD, ACTUAL_END_FIELD (int16 pairs)
//                   ROTATION (C-Motion's segment-pose group, as ezc3d reads
//                          it): USED (segments), FRAMES, DATA_START (the
//                          block after the point data), RATIO (1), RATE,
//                          LABELS and DESCRIPTIONS (char, 32 × USED)
//   DATA_START..  per frame, per point X Y Z residual as float32; a gap is
//                 0 0 0 with residual −1 (C3D's "invalid").
//   ROTATION:DATA_START..  per frame, per segment the 4×4 pose [R t; 0 0 0 1]
//                 (world from segment; t the segment's centre in POINT:UNITS)
//                 as 16 float32 column by column, then a float32 residual
//                 (0; −1 with a zero matrix for a gap). With the low-pass, filtered as the
//                 poses format filters segments (export.hpp, "poses").
// Coordinates: kcgmm's world, Z up (as most C3D producers), m or mm.
// At most 65535 frames and 32767 points (the header's 16-bit words).
#pragma once

#include <kcgmm/export/export.hpp>

#include <map>
#include <string>
#include <vector>

namespace kcgmm {

// Throws InputError(path) when it cannot be written, OptionError for more
// frames or points than C3D holds.
void write_c3d(const std::string& path, const MarkerTrajectories& markers, const ExportOptions& options = {});

struct C3dFile {
  double rate = 0;
  std::string units;
  int first_frame = 1;
  std::vector<std::string> labels;
  // [frame][point]; NaN for an invalid point (residual < 0). In `units`.
  std::vector<std::vector<Vec3>> points;
  // Every parameter, "GROUP:NAME" → its raw bytes' type (−1 char, 1 byte,
  // 2 int16, 4 float), dimensions and data.
  struct Parameter {
    int type = 0;
    std::vector<int> dimensions;
    std::vector<unsigned char> data;
  };
  std::map<std::string, Parameter> parameters;
};

// Reads an Intel float or integer C3D file's points. Throws InputError naming
// the file for anything else or a malformed file.
C3dFile read_c3d(const std::string& path);

}  // namespace kcgmm
