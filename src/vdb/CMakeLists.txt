# src/vdb: the .vdb frame reader, its own library (kcgmm_vdb) so that core
# needs no OpenVDB; it registers with core's frame readers
# (kcgmm/vdb/vdb.hpp: register_vdb_frames).
kcgmm_add_concept(kcgmm_vdb)

# OpenVDB (Debian libopenvdb-dev, ~60 MB with its dependencies: blosc, Imath,
# log4cplus, TBB). Linked by full path, as carve/ does with OpenCV, so the
# exported kcgmm::vdb target needs no extra find_dependency.
find_path(KCGMM_OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_library(KCGMM_OPENVDB_LIBRARY openvdb REQUIRED)
find_library(KCGMM_TBB_LIBRARY tbb REQUIRED)
find_library(KCGMM_IMATH_LIBRARY NAMES Imath Imath-3_1 REQUIRED)
target_include_directories(kcgmm_vdb SYSTEM PRIVATE ${KCGMM_OPENVDB_INCLUDE_DIR})
target_link_libraries(kcgmm_vdb PRIVATE ${KCGMM_OPENVDB_LIBRARY} ${KCGMM_TBB_LIBRARY} ${KCGMM_IMATH_LIBRARY})
if(TARGET vdb_test)
  # The test writes its .vdb files with the OpenVDB API itself.
  target_include_directories(vdb_test SYSTEM PRIVATE ${KCGMM_OPENVDB_INCLUDE_DIR})
  target_link_libraries(vdb_test PRIVATE ${KCGMM_OPENVDB_LIBRARY} ${KCGMM_TBB_LIBRARY} ${KCGMM_IMATH_LIBRARY})
endif()
