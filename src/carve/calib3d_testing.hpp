// cv::projectPoints for the camera tests (private). libopencv-calib3d-dev is
// not installed (see src/carve/CMakeLists.txt): without its header this is the
// declaration from opencv2/calib3d.hpp (OpenCV 4.6), linked against the runtime
// library libopencv_calib3d.so.406.
#pragma once

#include <opencv2/core.hpp>

#ifdef KCGMM_HAVE_CALIB3D_HEADER
#include <opencv2/calib3d.hpp>
#else
namespace cv {
CV_EXPORTS_W void projectPoints(InputArray objectPoints, InputArray rvec, InputArray tvec, InputArray cameraMatrix,
                                InputArray distCoeffs, OutputArray imagePoints, OutputArray jacobian = noArray(),
                                double aspectRatio = 0);
}  // namespace cv
#endif
