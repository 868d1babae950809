# src/carve/ffmpeg: libkcgmm_ffmpeg.so, the FFmpeg decoder and encoder behind
# carve's video.hpp, opened by dlopen when a video is first read or written
# (io/module_loader.hpp: FFmpeg's ~110 shared libraries cost every start of
# every program 20 ms when linked in).
#
# FFmpeg's libraries straight from Debian's -dev packages (libavformat-dev,
# libavcodec-dev, libavutil-dev, libswscale-dev: ~117 MB installed with their
# codec libraries) rather than libopencv-videoio-dev (~214 MB: the same FFmpeg
# plus GStreamer, imgcodecs, GDAL). README, design section.
find_package(PkgConfig REQUIRED)
pkg_check_modules(KCGMM_FFMPEG REQUIRED libavformat libavcodec libavutil libswscale)
add_library(kcgmm_ffmpeg MODULE decoder.cpp encoder.cpp module.cpp)
# Only the entry point is exported; the module's C++ (and any copy of a header's
# inline code) stays its own.
set_target_properties(kcgmm_ffmpeg PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/kcgmm)
target_include_directories(kcgmm_ffmpeg PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_include_directories(kcgmm_ffmpeg SYSTEM PRIVATE ${KCGMM_FFMPEG_INCLUDE_DIRS})
target_link_libraries(kcgmm_ffmpeg PRIVATE ${KCGMM_FFMPEG_LINK_LIBRARIES})
target_compile_options(kcgmm_ffmpeg PRIVATE -march=x86-64-v2)
install(TARGETS kcgmm_ffmpeg LIBRARY DESTINATION ${KCGMM_MODULE_INSTALL_DIR})
