#!/usr/bin/env bash
# Installs every Debian 12 package kcgmm needs to build and test. Idempotent:
# apt-get install skips what is already there. Append new packages to the one list.
set -euo pipefail
packages=(
  # carve/: OpenCV per-module packages only (not libopencv-dev, ~650 MB).
  # libopencv-calib3d406 is the runtime library only: camera_test calls
  # cv::projectPoints; libopencv-calib3d-dev would pull ~330 MB (highgui, ffmpeg, GDAL).
  libopencv-core-dev
  libopencv-imgproc-dev
  libopencv-calib3d406
  libpng-dev
)
apt-get install -y --no-install-recommends "${packages[@]}"
