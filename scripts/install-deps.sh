#!/usr/bin/env bash
# Installs every Debian 12 package kcgmm needs to build and test. Idempotent:
# apt-get install skips what is already there. Append new packages to the one list.
set -euo pipefail
packages=(
  # Toolchain and core libraries.
  build-essential
  cmake
  pkg-config
  libeigen3-dev
  libcli11-dev
  nlohmann-json3-dev
  libyaml-cpp-dev
  libgtest-dev
  libgmock-dev
  libbenchmark-dev
  # core/: the E-step's threads (src/fit/e_step.cpp: TBB's workers sleep where
  # OpenMP's spin, which stalls concurrent processes; OpenCV links it anyway).
  libtbb-dev
  # Python module and its tests (Debian's /usr/bin/python3).
  python3
  python3-dev
  pybind11-dev
  python3-numpy
  python3-pytest
  python3-sklearn
  # carve/: OpenCV per-module packages only (not libopencv-dev, ~650 MB).
  # libopencv-calib3d406 is the runtime library only: camera_test calls
  # cv::projectPoints; libopencv-calib3d-dev would pull ~330 MB (highgui, ffmpeg, GDAL).
  libopencv-core-dev
  libopencv-imgproc-dev
  libopencv-calib3d406
  libpng-dev
  # report/: the camera views embed JPEG pictures (libjpeg-turbo, ~1 MB; a photo is ~10x smaller than as PNG)
  libjpeg62-turbo-dev
  # carve/: anipose/Pose2Sim TOML calibrations (toml++, a 0.8 MB shared library;
  # see src/carve/CMakeLists.txt for why not toml11).
  libtomlplusplus-dev
  # report/: zlib for the embedded voxels; Debian's Chromium for the report's
  # headless-browser test (driven by playwright-core from npm: no browser download).
  zlib1g-dev
  chromium
  # src/vdb (kcgmm::vdb): .vdb frames (pulls libtbb-dev, blosc, Imath, log4cplus; ~60 MB).
  libopenvdb-dev
  # export/: glTF writing and reading (tinygltf as a shared library; pulls libstb0).
  libtinygltf-dev
  # docs/input-formats.md's .vdb example and scripts/format-examples.sh: writing
  # OpenVDB files from Python (pyopenvdb; pulls libboost-python/numpy).
  python3-openvdb
  # tests/batch: CTest batch_parallel_test shards `kcgmm batch` with GNU parallel
  # (docs/batch.md). Slurm is installed by scripts/slurm-local-test.sh only.
  parallel
  # carve/: video in (footage.hpp, video.hpp). FFmpeg's own -dev packages: ~117 MB
  # with their codec libraries (libx264 among them: the tests' H.264 clips are
  # encoded through libavcodec, so the ffmpeg CLI, ~151 MB, is not needed), where
  # libopencv-videoio-dev pulls the same FFmpeg plus GStreamer and more (~214 MB).
  libavformat-dev
  libavcodec-dev
  libavutil-dev
  libswscale-dev
)
# export/ (and report/): node and npm for the tests that run three.js under Node.
# Debian 12 gives nodejs 18 and npm 9. Only when missing: a machine with another
# node (NodeSource's nodejs bundles npm and conflicts with Debian's npm) keeps it.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi
# scripts/fuzz.sh only (install-deps.sh --fuzz): clang 14 with its libFuzzer,
# ASan and UBSan runtimes (libclang-rt-14-dev) and its OpenMP (libomp-14-dev);
# the suite and CI do not need them.
if [[ "${1:-}" == "--fuzz" ]]; then
  packages=(clang-14 libclang-rt-14-dev libomp-14-dev)
fi
# scripts/blender-import-check.sh only (install-deps.sh --blender): Blender 3.4,
# whose own BVH and glTF importers check the animation exports (Mixamo/Unity
# rigs, T-pose rest); ~100 MB, so the suite and CI do not install it.
if [[ "${1:-}" == "--blender" ]]; then
  packages=(blender)
fi
export DEBIAN_FRONTEND=noninteractive
# Install only when something is missing; a fresh machine has no package lists,
# so a failed install is retried once after `apt-get update`.
status=$(dpkg-query -W -f='${db:Status-Abbrev}\n' "${packages[@]}" 2>/dev/null || true)
if [ "$(grep -c '^ii' <<<"$status")" -lt "${#packages[@]}" ]; then
  apt-get install -y --no-install-recommends "${packages[@]}" ||
    { apt-get update && apt-get install -y --no-install-recommends "${packages[@]}"; }
fi
