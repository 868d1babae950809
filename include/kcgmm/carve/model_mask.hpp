// The fitted model seen by a calibrated camera: each component's ellipsoid
// projected into the camera's image, and the overlap of such a mask with a
// silhouette. Used by the seeded segmentation (carve) and the camera overlays
// of the report.
//
// Projection: each component N(μ_i, R_i Λ_i R_iᵀ) is the ellipsoid
// μ_i + R_i diag(k·√Λ_i) S² at k = sigma, tessellated (24 × 12 facets) and
// every facet projected through the camera (Camera::project: pinhole and
// distortion); the union of the filled facets is the segment's image. A facet
// with a vertex behind the camera (z_c ≤ 1 cm) or beyond the distortion's
// monotonic range is dropped.
#pragma once

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/image.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/pose.hpp>

#include <optional>

namespace kcgmm {

// Where `world` lands in `camera`'s image (pixels), or nothing when it is
// behind the camera (z_c ≤ 1 cm), beyond the distortion's monotonic range
// (`max_r2`: camera.max_radius2(), passed in since it is a search) or absurdly
// far outside the image (|p| ≥ 10⁶ px).
std::optional<Vec2> visible_pixel(const Camera& camera, double max_r2, const Vec3& world);

// Segment `segment`'s projected ellipsoid (1 channel, 255 inside) in
// `camera`'s image size.
Image project_segment_mask(const Model& model, const Pose& pose, int segment, const Camera& camera, double sigma = 2.0);

// The union of the projected ellipsoids (1 channel, 255 inside) in `camera`'s
// image size.
Image project_model_mask(const Model& model, const Pose& pose, const Camera& camera, double sigma = 2.0);

// |a ∩ b| / |a ∪ b| of two masks of one size (≥ 128 = set); NaN when both are
// empty. Throws InputError naming b.source when the sizes differ.
double mask_iou(const Image& a, const Image& b);

}  // namespace kcgmm
