# src/vdb/openvdb: libkcgmm_openvdb.so, libopenvdb's reading of a .vdb grid behind
# vdb.cpp's sandbox, opened by dlopen when a .vdb file is first read
# (io/module_loader.hpp: OpenVDB and its libraries cost every start of every
# program 20 ms when linked in).
#
# OpenVDB (Debian libopenvdb-dev, ~60 MB with its dependencies: blosc, Imath,
# log4cplus, TBB), linked by full path.
add_library(kcgmm_openvdb MODULE read.cpp)
# Default visibility, unlike the FFmpeg module: OpenVDB's grid types are
# header templates whose type_info must be the one libopenvdb has, or its
# gridPtrCast (a dynamic cast) fails on the grids it read.
set_target_properties(kcgmm_openvdb PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/kcgmm)
target_include_directories(kcgmm_openvdb PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_include_directories(kcgmm_openvdb SYSTEM PRIVATE ${KCGMM_OPENVDB_INCLUDE_DIR})
target_link_libraries(kcgmm_openvdb PRIVATE Eigen3::Eigen ${KCGMM_OPENVDB_LIBRARY} ${KCGMM_TBB_LIBRARY} ${KCGMM_IMATH_LIBRARY})
target_compile_options(kcgmm_openvdb PRIVATE -march=x86-64-v2)
install(TARGETS kcgmm_openvdb LIBRARY DESTINATION ${KCGMM_MODULE_INSTALL_DIR})
