// Visual-hull carving: the voxels whose centres project inside every silhouette.
//
// The grid: origin = bounds.min exactly, voxel (i, j, k) has its centre at
// origin + voxel_size·(i + ½, j + ½, k + ½) (VoxelGrid::center, world metres),
// n_axis = ⌈(max − min)/voxel_size⌉ (within 1e-6 of a voxel, so 3 m at 2 cm is
// 150), so the grid covers [min, min + n·voxel_size] ⊇ bounds.
//
// The visibility rule. A camera sees a voxel when it sees the voxel's centre
// (camera.hpp: in front by more than `near`, inside the distortion's monotonic
// range, pixel inside the image). A voxel is kept when
//   (1) every camera that sees it has it inside its silhouette (mask ≥ 128 at
//       the centre's pixel), and
//   (2) at least min_views cameras see it (default 0: all of them).
// So a camera is no evidence about a voxel outside its view, and a voxel seen
// by fewer than min_views cameras is dropped (one view does not bound depth).
// The default demands every camera: with 4 cameras in a ring, min_views = 2
// keeps ghost volumes where only two cones meet, far from the subject (the
// synthetic rig left blobs ~1 m away that the tracker latched onto); lower it
// only for a subject that leaves some camera's view.
// An empty silhouette therefore empties every voxel that camera sees.
//
// The default bounds (common_view_bounds) are the axis-aligned box around the
// region every camera sees (the intersection of the view frusta, near plane
// included), snapped outward to multiples of the voxel size; an unbounded or
// empty common view is an error that asks for explicit bounds. For a distorted
// camera the frustum is the one through the box around its undistorted image
// border (a little larger than the true view). The common view knows nothing of
// floors: for the capture sample it reaches 1.3 m below the floor, so pass
// bounds where the scene is known (a tighter grid is also faster).
//
// Speed: a coarse-to-fine (octree) pass. For a cell of 2^L voxels per side, the
// box spanned by its voxel centres is projected into each camera still
// undecided for it; the pixel rectangle bounding that footprint (corners in
// normalised coordinates, then interval arithmetic through the distortion) is
// tested against the silhouette's summed-area table (built per frame over the
// subject's bounding box only; outside it all is background). A camera for which the
// rectangle is all background empties the whole cell; one for which it is all
// subject, or entirely out of view, is settled for every voxel inside, and the
// remaining cameras go down to the 8 children. Only cells of 2 voxels per side
// with a camera still undecided test voxel centres one by one, with the same
// arithmetic as the per-voxel rule, so the result equals brute-force carving
// exactly (carve_test checks it).
#pragma once

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

struct Bounds {
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  // metres
};

struct CarveOptions {
  double voxel_size = 0.02;  // m
  int min_views = 0;         // cameras that must see a kept voxel (0: all)
  double near = 0.01;        // m in front of a camera to count as seen (>= 1e-3)
  // The most voxels a carve allocates, checked before allocating: the whole
  // grid for Carver::carve, the occupied box for Carver::carve_cropped.
  std::size_t max_voxels = std::size_t(1) << 30;
  // The most voxels the bounds may span for Carver::carve_cropped, which never
  // allocates them (a room-wide common view at 1 cm is 1.4 G voxels; the
  // octree visits the subject's surface, not the volume).
  std::size_t max_layout_voxels = std::size_t(1) << 40;
  int threads = 0;  // OpenMP threads, 0: the default
  // Each silhouette grown by this many pixels (a disk) before carving: a hull
  // that tolerates that much calibration or segmentation error, and is fatter
  // by as much (docs/measurements.md, "Fat hulls": the tracker on such hulls). 0: as given.
  int grow_px = 0;
  // The reason the options are invalid, naming the field; empty when valid.
  [[nodiscard]] std::string validate() const;
};

// The box around the region every camera sees (see above), not snapped.
// Throws InputError(source, ...) when that region is empty or unbounded.
Bounds common_view_bounds(const std::vector<Camera>& cameras, double near = 0.01, const std::string& source = "");
// `bounds` grown to the nearest multiples of `voxel_size`.
Bounds snap_outward(const Bounds& bounds, double voxel_size);
// The grid for `bounds` (dims, origin, voxel_size; occupied left empty).
// Throws OptionError for non-finite or empty bounds or a grid over
// `limit` voxels (0: options.max_voxels, the dense grid's limit).
VoxelGrid grid_layout(const Bounds& bounds, const CarveOptions& options, std::size_t limit = 0);

struct CarveReport {
  std::size_t occupied_voxels = 0;
  std::size_t cells_visited = 0;  // octree cells classified
  std::size_t voxel_tests = 0;    // voxel centres projected one by one (× cameras)
  // Index box of the occupied voxels, inclusive ({0,0,0}, {-1,-1,-1} when none).
  std::array<int, 3> occupied_min{0, 0, 0}, occupied_max{-1, -1, -1};
  double seconds = 0;
};

// Cameras and grid fixed once, then one carve per frame. Holds per-frame
// scratch (summed-area tables), so one Carver per thread.
class Carver {
 public:
  Carver(std::vector<Camera> cameras, const Bounds& bounds, const CarveOptions& options = {});
  const std::vector<Camera>& cameras() const { return cameras_; }
  const VoxelGrid& layout() const { return layout_; }
  const CarveOptions& options() const { return options_; }

  // The bounds may span up to max_layout_voxels (grid_layout); carve()
  // allocates the whole grid and throws OptionError beyond max_voxels,
  // carve_cropped() only the occupied box, checked against max_voxels.
  // silhouettes[c] belongs to cameras()[c]: 1 channel, exactly the camera's
  // width × height (else InputError naming silhouettes[c].source), ≥ 128 =
  // subject. `out` gets the layout and the occupancy.
  CarveReport carve(const std::vector<Image>& silhouettes, VoxelGrid& out);
  VoxelGrid carve(const std::vector<Image>& silhouettes, CarveReport* report = nullptr);
  // The hull cropped to its occupied voxels, cropped_to_box(carve(...), the
  // report's box), without a grid of the whole volume: the octree's occupied
  // boxes are collected and written into the cropped grid only (a room-sized
  // common view at 2 cm is 170 MB, which costs more than the carving).
  VoxelGrid carve_cropped(const std::vector<Image>& silhouettes, CarveReport* report = nullptr);

  // The rule applied to every voxel independently (slow; the reference the
  // octree is tested against).
  VoxelGrid carve_per_voxel(const std::vector<Image>& silhouettes);

 private:
  struct CameraData;
  std::vector<Camera> cameras_;
  CarveOptions options_;
  VoxelGrid layout_;
  std::vector<CameraData> data_;
  void load(const std::vector<Image>& silhouettes);
  // The octree over the layout: occupied voxels set in `occupied` (a zeroed
  // grid of the layout's dims) or, when it is null, their boxes (half-open
  // {i0, i1, j0, j1, k0, k1}) appended to `boxes`.
  CarveReport carve_into(const std::vector<Image>& silhouettes, std::uint8_t* occupied,
                         std::vector<std::array<int, 6>>* boxes, std::chrono::steady_clock::time_point start);

 public:
  ~Carver();
  Carver(Carver&&) noexcept;
  Carver& operator=(Carver&&) noexcept;
};

// ---------------------------------------------------------------------------
// Silhouette sequences on disk: DIR/<camera name>/<frame>.png.

// Frame file names (e.g. "000000.png"), sorted, of every frame any camera has.
// Throws InputError naming the missing file when some camera lacks a frame
// another camera has, or naming the folder when a camera's folder is missing
// or empty.
std::vector<std::string> list_silhouette_frames(const std::string& dir, const std::vector<Camera>& cameras);
// Masks a few pixels off the calibrated size: each camera takes the size of
// its mask DIR/<camera>/<frame> (fit_camera_to_image); the warnings returned.
std::vector<std::string> fit_cameras_to_masks(std::vector<Camera>& cameras, const std::string& dir,
                                              const std::string& frame);
// The silhouettes of one frame, in camera order, each checked against its
// camera's image size (InputError naming the file and both sizes).
std::vector<Image> read_silhouettes(const std::string& dir, const std::vector<Camera>& cameras,
                                    const std::string& frame);

struct CarveFrameReport {
  std::string frame;   // silhouette file name, e.g. "000000.png"
  std::string output;  // the binvox written
  CarveReport carve;
  double read_seconds = 0, write_seconds = 0;
};

struct CarveSequenceReport {
  Bounds bounds;                // as used
  bool default_bounds = false;  // true: from common_view_bounds
  std::array<int, 3> dims{0, 0, 0};
  std::vector<CarveFrameReport> frames;
  int threads = 1;              // frames carved in parallel
  double seconds = 0;           // wall time of the whole run
  std::vector<Camera> cameras;  // as used (sizes fitted to the masks: fit_camera_to_image)
  std::vector<std::string> warnings;
};

// Carves every frame of `silhouettes_dir` and writes out_dir/<frame stem>.binvox
// (write_binvox of the grid cropped to its occupied voxels, cropped_to_occupied). Bounds: `bounds` or, when absent, the
// snapped common view. Masks a few pixels off a camera's calibrated size are accepted with a warning
// (fit_camera_to_image, on the first frame's masks). Frames run in parallel (options.threads workers, each carving on
// one thread); `on_frame` is called under a lock, in completion order, and the reports come back in frame order. The
// output does not depend on threads.
CarveSequenceReport carve_sequence(
    const std::vector<Camera>& cameras, const std::string& silhouettes_dir, const std::string& out_dir,
    const std::optional<Bounds>& bounds, const CarveOptions& options,
    const std::function<void(const CarveFrameReport&, std::size_t done, std::size_t total)>& on_frame = {});

}  // namespace kcgmm
