// Silhouettes without a clean plate: the subject's colours, learnt from what moves.
//
// A temporal median (median_background) is a plate only where the subject
// moves on. A subject who balances in one place stays in the median with his
// torso and standing leg, and the masks against it hold only what moved: the
// arms, the swinging leg, the head (and ghosts, where the median holds the
// subject and the frame does not). The hull of those masks (kcgmm carve) keeps
// what all views agree on, and says where in the room the subject stands.
// Both seed a colour classification of every pixel:
//   - the region of interest of a frame, per camera: a vertical cylinder of
//     `radius` about the median (x, y) of the frame's seed hull (world Z up),
//     from `depth` below the hull's top to `headroom` above it (a standing
//     body), joined with the hull's voxels drawn as discs of `hull_margin`
//     (limbs held out beyond the cylinder). A frame whose hull is empty takes
//     the nearest frame's;
//   - the subject's colours: a histogram over L*a*b* (32³ bins, smoothed by
//     [1 2 1] along each axis) of the seed masks' pixels, eroded by
//     `erode_px`, where the hull's own voxels are seen (so a ghost of one
//     view is not learnt), over `sample_frames` frames spread over the footage;
//   - the room's colours: the same of the pixels outside the region (grown by
//     `background_margin` of the image height);
//   - a pixel inside the region is the subject's when ln p(subject) −
//     ln p(room) is at least `min_log_ratio`, or when the seed mask marks it
//     where the hull is seen; then an opening of radius 1.
// The carve's intersection of the views then removes most of what one view
// takes in by mistake (room colours like the subject's inside the region).
// A histogram rather than a mixture: every pixel of the frames can be counted
// (millions), in milliseconds, with no training to converge (OpenCV's ml::EM,
// tried first on a subsample, took minutes on the shared real footage).
//
// It fails where the subject's colours are the room's (a black trouser on a
// black walkway), where nothing of the subject moves (no seed: refused with a
// message), for a colour worn only on parts that never move (a shirt on a
// torso that stays put: its colour is never learnt), and for another person
// inside the region (docs/footage.md).
#pragma once

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/image.hpp>
#include <kcgmm/core/points.hpp>
#include <kcgmm/core/progress.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace kcgmm {

struct ColourSegmentationOptions {
  double radius = 0.4;              // m: the cylinder about the seed hull's footprint
  double depth = 2.0;               // m: the cylinder's reach below the hull's top
  double headroom = 0.1;            // m: above the hull's top
  double hull_margin = 0.1;         // m: each seed voxel drawn as a disc of this radius
  int sample_frames = 50;           // frames whose pixels are counted into the colour histograms
  int erode_px = 4;                 // the seed masks eroded before their colours are taken
  double background_margin = 0.02;  // of the image height: the region grown before the room's pixels
  double min_log_ratio = 2.0;       // ln p(subject) − ln p(room) at which a pixel is the subject's
  std::string validate() const;     // empty when valid
};

// The region of interest (1 channel, 255 inside) of one frame in one camera
// from its seed hull's points (world, m). An empty hull gives an empty region.
Image colour_region(const Camera& camera, const PointSet& hull, const ColourSegmentationOptions& options);

struct ColourSegmentationReport {
  std::vector<std::string> cameras;
  std::vector<std::size_t> subject_samples, room_samples;  // per camera
  std::vector<double> subject_fraction;                    // of the region marked subject, mean over frames
  std::size_t frames = 0;                                  // per camera
};

// Every camera's every frame: seed masks SEED_MASKS/<camera>/<name> (the
// footage's frame names) and the seed hulls in `seed_hulls` (a frame folder,
// one frame per footage frame in order). Writes out_dir/<camera>/<name>.
// Throws InputError naming the folder when the hulls do not match the footage
// or no hull holds a voxel, and naming the camera when its seed masks give too
// few subject pixels to learn from.
ColourSegmentationReport colour_silhouettes(const std::vector<Camera>& cameras,
                                            const std::vector<CameraFootage>& footage, const std::string& seed_masks,
                                            const std::string& seed_hulls, const std::string& out_dir,
                                            const ColourSegmentationOptions& options,
                                            const ProgressCallback& progress = {});

}  // namespace kcgmm
