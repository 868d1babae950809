# src/carve: every .cpp here is in kcgmm_carve, every _test.cpp a test.
kcgmm_add_concept(kcgmm_carve)

# OpenCV, only the modules used, from Debian's per-module packages
# (libopencv-core-dev, libopencv-imgproc-dev: ~35 MB, not libopencv-dev):
# imgproc for morphology and connected components in silhouette extraction.
find_path(KCGMM_OPENCV_INCLUDE_DIR opencv2/imgproc.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(KCGMM_OPENCV_CORE opencv_core REQUIRED)
find_library(KCGMM_OPENCV_IMGPROC opencv_imgproc REQUIRED)
# PNG through libpng (already installed) rather than opencv imgcodecs, whose
# -dev package pulls ~140 MB of codecs and GDAL.
find_package(PNG REQUIRED)
target_include_directories(kcgmm_carve SYSTEM PRIVATE ${KCGMM_OPENCV_INCLUDE_DIR} ${PNG_INCLUDE_DIRS})
target_link_libraries(kcgmm_carve PRIVATE ${KCGMM_OPENCV_IMGPROC} ${KCGMM_OPENCV_CORE} ${PNG_LIBRARIES})

# TOML calibrations (anipose, Pose2Sim, ...) through toml++ (libtomlplusplus-dev,
# Debian's build is a shared library: the two files that include it define
# TOML_HEADER_ONLY=0 themselves, which keeps its 17k-line implementation out of
# our compile and the other files' compile lines, hence ccache entries, as they were). Chosen over toml11 3.7 (header-only) for
# TOML 1.0 support and for the line of every node, which the errors cite.
find_path(KCGMM_TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h REQUIRED)
find_library(KCGMM_TOMLPLUSPLUS_LIBRARY tomlplusplus REQUIRED)
target_include_directories(kcgmm_carve SYSTEM PRIVATE ${KCGMM_TOMLPLUSPLUS_INCLUDE_DIR})
target_link_libraries(kcgmm_carve PRIVATE ${KCGMM_TOMLPLUSPLUS_LIBRARY})

# camera_test checks our projection against cv::projectPoints. Debian's
# libopencv-calib3d-dev depends on features2d-dev → highgui-dev → videoio,
# imgcodecs, ffmpeg, GDAL (~330 MB), so we install only the runtime library
# libopencv-calib3d406 (~3 MB) and, without its header, the test declares the
# one function it calls. With the -dev package present the header is used.
# camera_files_test also reads TOML with toml++ itself (the parameters it hands
# to cv::projectPoints come from the file, not through our reader).
foreach(test camera_test camera_files_test)
  if(TARGET ${test})
    find_library(KCGMM_OPENCV_CALIB3D NAMES opencv_calib3d libopencv_calib3d.so.406 REQUIRED)
    find_path(KCGMM_OPENCV_CALIB3D_HEADER opencv2/calib3d.hpp PATH_SUFFIXES opencv4)
    target_include_directories(${test} SYSTEM PRIVATE ${KCGMM_OPENCV_INCLUDE_DIR} ${KCGMM_TOMLPLUSPLUS_INCLUDE_DIR})
    target_link_libraries(${test} PRIVATE ${KCGMM_OPENCV_CALIB3D} ${KCGMM_OPENCV_CORE} ${KCGMM_TOMLPLUSPLUS_LIBRARY})
    if(KCGMM_OPENCV_CALIB3D_HEADER)
      target_compile_definitions(${test} PRIVATE KCGMM_HAVE_CALIB3D_HEADER=1)
    endif()
  endif()
endforeach()
if(TARGET silhouette_test)
  target_include_directories(silhouette_test SYSTEM PRIVATE ${KCGMM_OPENCV_INCLUDE_DIR})
endif()
if(TARGET png_test)
  # The test writes grey+alpha and hand-made PNGs with libpng and zlib itself.
  find_package(ZLIB REQUIRED)
  target_include_directories(png_test SYSTEM PRIVATE ${PNG_INCLUDE_DIRS})
  target_link_libraries(png_test PRIVATE ${PNG_LIBRARIES} ZLIB::ZLIB)
endif()

# Video in and out (video.cpp): FFmpeg in its own module, opened on first use
# (ffmpeg/CMakeLists.txt); carve itself links no FFmpeg library.
add_subdirectory(ffmpeg)
add_dependencies(kcgmm_carve kcgmm_ffmpeg)

# The silhouette's per-pixel test vectorises only without errno from sqrt and
# without trapping floating-point compares: neither changes a value (no
# reassociation, no fast-math), and nothing here reads errno or FP traps.
set_source_files_properties(silhouette.cpp TARGET_DIRECTORY kcgmm_carve
                            PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
