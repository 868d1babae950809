// Test helper shared by the track/ tests that need a real body clip (private).
#pragma once

#include "io/test_scratch.hpp"

#include <kcgmm/carve/carve.hpp>
#include <kcgmm/synth/body.hpp>

#include <optional>

namespace kcgmm::test {

inline constexpr const char* kWalkMotion = "data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh";
inline constexpr const char* kRunMotion = "data/mocap/bandai-namco/dataset-2_run_normal_001.bvh";

// The first `frames` frames of a motion (default the Bandai walk) on the
// MakeHuman body in the synthetic 4-camera rig (no colour images), written to
// DIR/capture (cameras, silhouettes, truth.jsonl, init.json), and carved at 2 cm
// into DIR/frames.
// grow_px: the masks grown before carving (CarveOptions::grow_px), a fatter hull.
inline void make_carved_clip(const ScratchDir& dir, int frames, const char* motion = kWalkMotion, int grow_px = 0) {
  BodySynthOptions synth;
  synth.motion = motion;
  synth.frames = frames;
  synth.images = false;
  synthesize_body(dir.file("capture"), synth);
  CarveOptions carve;
  carve.voxel_size = 0.02;
  carve.grow_px = grow_px;
  carve_sequence(read_cameras(dir.file("capture/cameras.json")), dir.file("capture/silhouettes"), dir.file("frames"),
                 std::nullopt, carve);
}

}  // namespace kcgmm::test
