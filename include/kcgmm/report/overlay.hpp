// The fitted model drawn over each camera's own frames, and the overlap of the
// projected model with the silhouette: how a user without ground truth judges
// a run on real footage.
//
// Projection: each component N(μ_i, R_i Λ_i R_iᵀ) is the ellipsoid
// μ_i + R_i diag(k·√Λ_i) S² at k = sigma (2σ: about the extent of a uniform
// solid, as `kcgmm render`), tessellated (24 × 12 facets) and every facet
// projected through the calibrated camera (Camera::project: pinhole and
// distortion); the union of the filled facets is the segment's image. A facet
// with a vertex behind the camera (z_c ≤ 1 cm) or beyond the distortion's
// monotonic range is dropped.
//
// IoU of camera c in a frame: |M ∩ S| / |M ∪ S| over pixels, M the union of
// every segment's image, S the silhouette (≥ 128); NaN when both are empty. It
// says how well the model explains what the camera saw: 1 is a perfect cover;
// thin limbs and a silhouette that holds more than the subject (a second
// person, a shadow) lower it; a model that has left the subject gives near 0.
//
// What a picture shows, over the frame: the silhouette (when given) tinted
// blue, every segment's outline in its colour (render.hpp: segment_color), the
// skeleton (joints and sites joined through each segment, dark on a white
// halo), and a caption with the camera, the frame and its IoU.
#pragma once

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/image.hpp>
#include <kcgmm/carve/model_mask.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/progress.hpp>
#include <kcgmm/report/render.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace kcgmm {

struct OverlayOptions {
  double sigma = 2.0;  // ellipsoid size in standard deviations
  bool ellipsoids = true, skeleton = true, caption = true;
  double line_width = 0;  // pixels; 0: height / 480, at least 1
  double silhouette_alpha = 0.35;
  // > 0: also out_dir/montage/frame_NNNNNN.png, every camera's picture side
  // by side, each scaled to this height (pixels): one small image per frame.
  int montage_height = 0;
  // Empty when valid, else the reason (names the field).
  std::string validate() const;
};

// `frame` (RGB, the camera's size) with the model drawn over it; `silhouette`
// (optional, 1 channel) is tinted and gives the caption's IoU (`iou_out`).
Image draw_overlay(const Model& model, const Pose& pose, const std::map<std::string, Vec3>& joints,
                   const Camera& camera, const Image& frame, const Image* silhouette, const OverlayOptions& options,
                   const std::string& caption = "", double* iou_out = nullptr);

struct OverlayFrame {
  long frame = 0;
  std::string camera, path;
  double iou = 0;  // NaN without silhouettes
};

struct OverlayReport {
  std::vector<OverlayFrame> frames;  // frame order, then camera order
  std::vector<std::string> cameras;
  std::vector<double> mean_iou, min_iou;  // per camera (NaN without silhouettes)
  std::vector<std::string> warnings;      // image sizes fitted (fit_camera_to_image)
  std::string iou_table;                  // the CSV written (path), "" without silhouettes
  std::vector<std::string> montages;      // paths (with montage_height)
};

// For the selected records (render.hpp's RenderSelection; record frame k is
// footage frame k of every camera), writes out_dir/<camera>/frame_NNNNNN.png
// and, with `silhouettes_dir` (DIR/<camera>/<frame>.png, the k-th name in
// order is frame k), out_dir/iou.csv: `frame,camera,iou` per line. `footage`
// gives the pictures under the drawing; empty: the silhouettes in grey.
// Throws InputError for a record frame beyond the footage or a missing
// segment; OptionError for invalid options.
OverlayReport render_camera_overlays(const Model& model, const std::vector<PoseRecord>& estimate,
                                     const std::string& poses_name, const std::vector<Camera>& cameras,
                                     const std::vector<CameraFootage>& footage, const std::string& silhouettes_dir,
                                     const RenderSelection& selection, const OverlayOptions& options,
                                     const std::string& out_dir, const ProgressCallback& progress = {});

// The report's camera views (report.hpp: ReportInputs.camera_views): for every
// record, per camera, the IoU of the projected model with the silhouette (the
// same number as render_camera_overlays' for that frame), and for every
// every-th record (in frame order, from the first) the picture of
// draw_overlay (without caption) scaled to `height`, as JPEG.
struct CameraViewOptions {
  long every = 10;        // a picture of every N-th record
  int height = 360;       // picture height in pixels (never enlarged)
  int jpeg_quality = 80;  // 1–100
  OverlayOptions overlay;
  std::string validate() const;
};

struct CameraViews {
  std::vector<std::string> cameras;
  std::vector<long> frames;                                      // the records' frame numbers, in order
  std::vector<std::vector<double>> iou;                          // [camera][record]; NaN without silhouettes
  std::vector<std::size_t> picture_records;                      // indices into `frames` with a picture
  std::vector<std::vector<std::vector<std::uint8_t>>> pictures;  // [camera][picture]: JPEG
  std::vector<int> width;                                        // per camera, of the pictures
  int height = 0;
  std::vector<std::string> warnings;  // image sizes fitted (fit_camera_to_image)
};

// As render_camera_overlays, for every record (pictures of every
// options.every-th); writes nothing. progress(done, total) per record.
CameraViews camera_views(const Model& model, const std::vector<PoseRecord>& estimate, const std::string& poses_name,
                         const std::vector<Camera>& cameras, const std::vector<CameraFootage>& footage,
                         const std::string& silhouettes_dir, const CameraViewOptions& options,
                         const ProgressCallback& progress = {});

}  // namespace kcgmm
