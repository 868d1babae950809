// The limb search's image agreement (track.hpp's ImageAgreement,
// LimbSearchOptions::min_gain_with_images) from silhouettes: the mean over
// the cameras of the IoU of the projected model (project_model_mask,
// model_mask.hpp, at 2 sigma) with the frame's silhouette. A visual hull's
// ghost volume is consistent with every silhouette, but a limb put there
// leaves its own silhouette uncovered in some camera: the IoU falls.
#pragma once

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/image.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/track.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace kcgmm {

// The silhouettes of tracked frame `index`, one per camera, in camera order.
using FrameMasks = std::function<std::vector<Image>(std::size_t index)>;

// The same masks, each frame's read once while it is asked for again and
// again: the limb search scores the estimate and every start it asks about on
// one frame (a PNG decode, or a copy out of the pipeline, per camera each).
FrameMasks last_frame_cached(FrameMasks masks);

// `cameras` must have the masks' image sizes (fit_camera_to_image).
ImageAgreement silhouette_agreement(const Model& model, std::vector<Camera> cameras, FrameMasks masks);

// The silhouettes of a folder DIR/<camera>/<frame>.png for the tracked frames
// of `frames`: frame k's file is its name's stem with ".png" (the binvox frames
// `kcgmm carve` or `kcgmm pipeline` made from these silhouettes). The cameras
// are fitted to the first mask's size of each (warnings appended); a missing
// or unreadable mask is an InputError naming the file, raised when that
// frame's agreement is first asked for.
ImageAgreement silhouette_agreement_from_folder(const Model& model, std::vector<Camera> cameras, const std::string& dir,
                                                const FrameSource& frames,
                                                std::vector<std::string>* warnings = nullptr);

}  // namespace kcgmm
