// Footage to voxels frame by frame, with the stages of successive frames
// overlapped on threads: what `kcgmm pipeline` tracks from.
//
// LiveFrames is a FrameSource whose frame k is made on demand from the
// cameras' images, in memory:
//   read      the frame's image of every camera (PNG decode or video decode),
//             or its ready masks;
//   segment   the silhouettes (BackgroundModel::extract, silhouette.hpp);
//   carve     the visual hull (Carver, carve.hpp), cropped to its occupied
//             voxels and turned into points exactly as a binvox round trip
//             would (binvox_points, voxel_grid.hpp).
// So the tracker gets, bit for bit, the points of the staged route (masks
// written, carve_sequence's binvox files read back), and the frame names that
// route gives (FRAMES_DIR/<frame stem>.binvox, natural order as open_frames).
//
// Threads. One reader thread reads frames in order (a video decodes only in
// order); `workers` threads segment and carve, each frame on one thread with
// its own Carver; frames are handed out by index, whatever order the workers
// finish in. The tracker runs in the caller's thread and pulls frames with
// load(), so with the stages overlapped the slowest one sets the rate. Memory
// is bounded: frames are made at most `depth` ahead of the oldest frame not
// yet released (release_through) or of the furthest one load() has asked for,
// whichever is later (the recovery search's look-ahead and automatic
// initialisation read some frames early and again later: a frame stays until
// it is released), so at most depth + (asked − released) frames are held.
// `serial`: no threads, each frame made in load() when first asked for (the
// same work one stage after the other: the baseline the overlap is measured
// against).
//
// Errors. A frame whose images fail to read, decode or carve is an error of
// that frame: load() of it (or of any later frame) rethrows it, and no frame
// after it is made; the earlier frames are still handed out, so a tracker
// streams them first (track.hpp).
#pragma once

#include <kcgmm/carve/carve.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/frames.hpp>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

// Where a frame's masks come from: colour footage against one background per
// camera (camera order), or ready masks SILHOUETTES_DIR/<camera>/<frame>.png.
struct MaskInput {
  std::vector<CameraFootage> footage;
  std::vector<Image> backgrounds;
  std::string silhouettes_dir;
};

struct LiveFramesOptions {
  int workers = 0;  // segment-and-carve threads (0: hardware threads − 1, at least 1)
  // Frames made ahead of the oldest unreleased or the furthest asked-for one
  // (0: workers + 2 + lookahead).
  std::size_t depth = 0;
  // Frames the tracker asks for ahead of the one it fits, every few frames (the
  // limb and recovery searches' look-ahead): the default depth keeps that many
  // more ready, so a search does not wait for each of them in turn (the
  // synthetic walk, 273 frames on 2 cores: 46 → 53 frames/s; docs/measurements.md).
  std::size_t lookahead = 0;
  bool serial = false;  // no threads: each frame made in load()
  // 0: every carved voxel. Otherwise load() hands out at most this many points
  // (subsample_points, as FrameReadOptions::max_points does for frame files);
  // the frames kept on disk stay whole.
  std::size_t max_points = 0;
  // The names of the frames (FRAMES_DIR/<frame stem>.binvox), and with
  // keep_frames the folder the binvox files are written to, beside the masks
  // in silhouettes_out/<camera>/<frame>.png (colour footage only).
  std::string frames_dir;
  bool keep_frames = false;
  std::string silhouettes_out;
  // Each made frame's masks are kept with its points until it is released
  // (masks(): the limb search's silhouette agreement).
  bool keep_masks = false;
  // The reason the options are invalid, naming the field; empty when valid.
  [[nodiscard]] std::string validate() const;
};

// Per frame (seconds; the times since the source was made, the durations of
// each stage).
struct FrameTiming {
  double read_start = 0;                                 // its images began to be read
  double ready = 0;                                      // its points were ready
  double loaded = 0;                                     // load() last handed them out
  double decode = 0, segment = 0, carve = 0, write = 0;  // write: keep_frames' files
  int opened = 0;  // its cameras' masks opened by SilhouetteOptions::kOpenAuto (a noisy image)
};

class LiveFrames : public FrameSource {
 public:
  // `cameras` are fitted to the images' sizes (fit_camera_to_image: warnings());
  // bounds: `bounds` or the snapped common view, as carve_sequence. Checks
  // every input it can before the first frame (throws InputError/OptionError);
  // with threads, starts reading.
  LiveFrames(const std::vector<Camera>& cameras, MaskInput input, const std::optional<Bounds>& bounds,
             const CarveOptions& carve, const SilhouetteOptions& silhouette, const LiveFramesOptions& options);
  ~LiveFrames() override;  // stops the threads and waits for them

  std::size_t size() const override;
  std::string name(std::size_t index) const override;
  // Blocks until frame `index` is made; rethrows its error (see above).
  PointSet load(std::size_t index) const override;
  // Frames up to `index` will not be loaded again: their memory is freed and
  // the reader may go on.
  void release_through(std::size_t index);
  // The timing of a frame made (zeros for one not yet made or released).
  FrameTiming timing(std::size_t index) const;
  // With keep_masks: frame `index`'s masks, camera order (blocks as load()
  // does; a released frame or keep_masks off: std::logic_error).
  std::vector<Image> masks(std::size_t index) const;
  // The cameras as used: fitted to the images' sizes.
  const std::vector<Camera>& cameras() const;

  const std::vector<std::string>& warnings() const;
  const Bounds& bounds() const;
  bool default_bounds() const;
  const VoxelGrid& layout() const;  // dims, origin, voxel size of the carve
  int workers() const;              // 0 when serial
  double seconds() const;           // since the source was made (FrameTiming's clock)

  LiveFrames(const LiveFrames&) = delete;
  LiveFrames& operator=(const LiveFrames&) = delete;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// A frame's line of `kcgmm pipeline --timing FILE` (JSON, milliseconds;
// docs/pipeline.md): the FrameTiming plus `written`, when its pose was written
// (and sent), latency = written − read_start, track = written − loaded.
std::string timing_json_line(std::size_t index, const std::string& name, const FrameTiming& timing, double written);

}  // namespace kcgmm
