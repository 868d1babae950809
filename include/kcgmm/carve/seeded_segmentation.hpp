// Silhouettes without a clean plate: segmentation seeded by the model.
//
// Real recordings rarely have an empty-scene plate, and a subject who stays
// in one place never uncovers part of the floor, so a temporal median takes
// that part for background. Here the tracked body, projected into the view
// (model_mask.hpp, project_model_mask), seeds OpenCV's GrabCut (imgproc;
// Rother et al. 2004: colour GMMs of foreground and background, refined by
// graph cuts):
//   - sure foreground: the model's mask eroded by erode_fraction of its height
//     (the body's core, where a correct fit is surely on the subject);
//   - probable foreground: the rest of the model's mask dilated by
//     dilate_fraction, and the pixels a prior mask (a median-background
//     silhouette, when given) marks inside the box;
//   - probable background: the rest of the model's box padded by box_padding
//     of its size on every side;
//   - sure background: outside that box.
// GrabCut runs on the box only, scaled so its longer side is at most
// max_side pixels (GrabCut costs about 1 s per megapixel and iteration), and
// its result is scaled back; then only the connected components that touch
// the model's mask are kept.
//
// It fails where the seed is wrong (a model off the subject marks the wrong
// pixels as sure foreground, and the error feeds itself), where the subject's
// colours are the background's (a dark trouser on a dark floor), and for
// another person inside the padded box (the docs give the measurements).
#pragma once

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/image.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/progress.hpp>

#include <functional>
#include <string>
#include <vector>

namespace kcgmm {

struct SeededSegmentationOptions {
  double sigma = 2.0;             // model ellipsoids at this many standard deviations
  double erode_fraction = 0.02;   // of the model mask's height: sure foreground
  double dilate_fraction = 0.03;  // of the model mask's height: probable foreground
  double box_padding = 0.15;      // of the box's size on every side
  int iterations = 3;             // GrabCut iterations
  int max_side = 480;             // pixels of the box's longer side GrabCut works on
  std::string validate() const;   // empty when valid
};

// The subject's mask (1 channel, 255) in `frame` (RGB) from the model's mask
// (project_model_mask, the frame's size) and an optional prior mask. An empty
// model mask gives an empty result.
Image seeded_silhouette(const Image& frame, const Image& model_mask, const Image* prior,
                        const SeededSegmentationOptions& options);

// Every camera's every frame: the record of frame k (`poses`, by frame number;
// a frame without a record uses the nearest earlier one) seeds frame k;
// `prior_dir` (optional) holds masks DIR/<camera>/<name>, the footage's frame
// names. Writes out_dir/<camera>/<name>. Returns the mean IoU of the result
// with the model's mask per camera (a sanity number: the seed and the cut agree).
std::vector<double> refine_silhouettes(const Model& model, const std::vector<PoseRecord>& poses,
                                       const std::string& poses_name, const std::vector<Camera>& cameras,
                                       const std::vector<CameraFootage>& footage, const std::string& prior_dir,
                                       const std::string& out_dir, const SeededSegmentationOptions& options,
                                       const ProgressCallback& progress = {});

}  // namespace kcgmm
