// Steps that go over every camera's footage, one thread per camera (a video
// is decoded in order), shared by the plate-free silhouette routes (private).
#pragma once

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/core/error.hpp>

#include <atomic>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

namespace kcgmm::detail {

// The cameras fitted to their footage's image size, and out_dir/<camera>/ made.
inline std::vector<Camera> cameras_for_footage(std::vector<Camera> cameras, const std::vector<CameraFootage>& footage,
                                               const std::string& out_dir) {
  std::error_code error;
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    fit_camera_to_image(cameras[c], footage[c].width, footage[c].height, footage[c].path);
    std::filesystem::create_directories(std::filesystem::path(out_dir) / cameras[c].name, error);
    if (error) throw InputError(out_dir, "cannot create output folder: " + error.message());
  }
  return cameras;
}

// body(c, failed) for every camera c, in parallel; `failed` turns true when
// one of them throws, so the others can stop early. The first camera's error
// (in camera order) is rethrown.
template <class Body>
void for_each_camera(std::size_t cameras, const Body& body) {
  std::vector<std::exception_ptr> errors(cameras);
  std::atomic<bool> failed{false};
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t c = 0; c < cameras; ++c) {
    try {
      body(c, failed);
    } catch (...) {
      errors[c] = std::current_exception();
      failed.store(true);
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace kcgmm::detail
