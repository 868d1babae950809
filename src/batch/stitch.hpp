// Stitching a sequence tracked in overlapping chunks (kcgmm batch --chunk;
// private to batch/).
//
// Chunk k covers frames [first_k, end_k); consecutive chunks overlap, first_{k+1}
// < end_k, and each was tracked on its own from its own start (the automatic
// initialisation, or the manifest's init for chunk 0). At each overlap, with A
// the stitched result so far (its last chunk) and B the next chunk:
//  1. Left/right: the mean joint distance over the overlap frames between A and
//     B (d_same) and between A and B with every left_/right_ name swapped
//     (d_swap). When d_swap < d_same / 2, B was initialised facing the other
//     way (or its limbs on the other sides) and all of B's records are
//     relabelled left <-> right (joints, segments, weights, support): the joint
//     positions then agree with A's; the segments' rotations stay as fitted.
//  2. Seam: the overlap frame where A and B (relabelled) are closest (mean joint
//     distance; the first such frame) is B's first frame in the output; the
//     frames before it are A's. Without overlap, B starts at its first frame.
// Every output frame comes from exactly one chunk, in frame order. Memory: two
// chunks' records at a time.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace kcgmm::batch {

struct ChunkFile {
  std::string poses;               // the chunk's poses.jsonl
  std::size_t first = 0, end = 0;  // frames [first, end)
};

struct SeamReport {
  std::size_t chunk = 0;         // B's index (≥ 1)
  std::size_t overlap = 0;       // frames in the overlap
  double same = 0, swapped = 0;  // m: mean joint distance A–B, A–B swapped (NaN without joints)
  bool relabelled = false;
  std::size_t seam = 0;      // B's first frame in the output
  double seam_distance = 0;  // m, A–B at the seam frame
};

struct StitchReport {
  std::size_t frames = 0;
  std::vector<SeamReport> seams;
  std::size_t relabelled = 0;
};

// Writes the stitched records to out_path (atomically). Throws InputError(poses
// file, ...) when a chunk's records are not its frames first..end-1, one each,
// in order, or are not pose records.
StitchReport stitch_chunks(const std::vector<ChunkFile>& chunks, const std::string& out_path);

// One line per seam, for log.txt.
std::string describe(const StitchReport& report);

}  // namespace kcgmm::batch
