cmake_minimum_required(VERSION 3.25)
project(kcgmm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(KCGMM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KCGMM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(KCGMM_BUILD_PYTHON "Build the Python module" ON)
option(KCGMM_FUZZ "Build the libFuzzer targets of fuzz/ (clang; scripts/fuzz.sh)" OFF)

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(TBB REQUIRED)

add_compile_options(-Wall -Wextra)
# GCC 12 reports a false -Wrestrict inside std::string's operator+ (GCC bug 105329).
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The library, one target per area (docs/architecture.md), each with its
# public headers in include/kcgmm/<area>/ and its sources contributed by the
# concept folders under src/:
#   kcgmm::core      model, io of frames and poses, fit, track, eval, BVH clips
#                    (Eigen, yaml-cpp, nlohmann-json, OpenMP, TBB only)
#   kcgmm::vdb       .vdb frames (OpenVDB), registered into core's frame readers
#   kcgmm::carve     cameras, calibrations, silhouettes, images, video, carving (OpenCV, libpng, toml++, FFmpeg)
#   kcgmm::synth     synthetic hand (synth/hand) and body (synth/body) sequences
#   kcgmm::report    the HTML report, renders, camera overlays (zlib, libjpeg, the web front-end)
#   kcgmm::export    BVH, glTF, TRC, MOT, C3D, CSV (tinygltf)
#   kcgmm::pipeline  footage to voxels frame by frame
#   kcgmm::batch     manifests of sequences
#   kcgmm::kcgmm     all of them (the CLI, Python, tests)
function(kcgmm_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPENDS")
  add_library(kcgmm_${name})
  add_library(kcgmm::${name} ALIAS kcgmm_${name})
  set_target_properties(kcgmm_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME kcgmm_${name})
  target_include_directories(kcgmm_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(kcgmm_${name} PUBLIC Eigen3::Eigen ${arg_DEPENDS}
                        PRIVATE yaml-cpp nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX TBB::tbb)
  target_compile_definitions(kcgmm_${name} PRIVATE KCGMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(kcgmm_${name} PRIVATE -march=x86-64-v2)
  list(APPEND KCGMM_LIBRARIES kcgmm_${name})
  set(KCGMM_LIBRARIES ${KCGMM_LIBRARIES} PARENT_SCOPE)
endfunction()
set(KCGMM_LIBRARIES "")
kcgmm_library(core)
# Built-in models are also looked up where `install` puts them (model_file.cpp).
target_compile_definitions(kcgmm_core PRIVATE KCGMM_INSTALL_MODEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/kcgmm/models")
kcgmm_library(vdb DEPENDS kcgmm_core)
kcgmm_library(carve DEPENDS kcgmm_core)
kcgmm_library(synth DEPENDS kcgmm_core kcgmm_carve)
kcgmm_library(report DEPENDS kcgmm_core kcgmm_carve)
kcgmm_library(export DEPENDS kcgmm_core)
kcgmm_library(pipeline DEPENDS kcgmm_core kcgmm_carve)
kcgmm_library(batch DEPENDS kcgmm_core kcgmm_carve kcgmm_report)
add_library(kcgmm INTERFACE)
add_library(kcgmm::kcgmm ALIAS kcgmm)
target_link_libraries(kcgmm INTERFACE ${KCGMM_LIBRARIES})

if(KCGMM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

# kcgmm_add_test(NAME source.cpp...): a GoogleTest program run by CTest from the
# source root, so tests find data and models/ by relative path.
function(kcgmm_add_test name)
  if(NOT KCGMM_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE kcgmm GTest::gtest_main nlohmann_json::nlohmann_json yaml-cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE KCGMM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" KCGMM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

# kcgmm_add_concept(LIBRARY): every foo.cpp in the calling folder goes into LIBRARY
# and every foo_test.cpp beside it becomes a test of its own. A folder with extra
# dependencies links them in its own CMakeLists.txt after this call.
function(kcgmm_add_concept library)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  foreach(source IN LISTS sources)
    get_filename_component(stem ${source} NAME_WE)
    if(stem MATCHES "_test$")
      kcgmm_add_test(${stem} ${source})
    else()
      target_sources(${library} PRIVATE ${source})
    endif()
  endforeach()
endfunction()

add_subdirectory(src/model)
add_subdirectory(src/fit)
add_subdirectory(src/io)
add_subdirectory(src/track)
add_subdirectory(src/vdb)
add_subdirectory(src/synth/hand)
add_subdirectory(src/synth/body)
add_subdirectory(src/eval)
add_subdirectory(src/mocap)
add_subdirectory(src/carve)
add_subdirectory(src/report)
add_subdirectory(src/export)
add_subdirectory(src/batch)
add_subdirectory(src/pipeline)
add_subdirectory(apps/kcgmm)
if(KCGMM_BUILD_TESTS)
  # An outside project that finds the installed kcgmm and links kcgmm::core
  # alone (tests/consumer/).
  add_test(NAME consumer_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/consumer/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR}/consumer_test)
  set_tests_properties(consumer_test PROPERTIES TIMEOUT 300)
endif()
# The layer check (docs/architecture.md): io includes nothing above it, and the
# check fails on a planted upward include.
add_test(NAME layers_test COMMAND /usr/bin/python3 scripts/check-layers.py WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME layers_self_test COMMAND /usr/bin/python3 scripts/check-layers.py --self-test
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
if(KCGMM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(KCGMM_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# The fuzz targets (KCGMM_FUZZ) or, with the tests, their regression replay.
add_subdirectory(fuzz)

install(TARGETS kcgmm ${KCGMM_LIBRARIES} EXPORT kcgmmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/kcgmm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/kcgmm/models)
install(EXPORT kcgmmTargets NAMESPACE kcgmm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kcgmm)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/kcgmmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/kcgmmConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kcgmm)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kcgmmConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kcgmmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/kcgmmConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kcgmm)
