# src/io: every .cpp here is in the library, every _test.cpp a test.
kcgmm_add_concept()

# OpenVDB for .vdb frames (Debian libopenvdb-dev, ~60 MB with its dependencies:
# blosc, Imath, log4cplus, TBB). Linked by full path, as carve/ does with OpenCV,
# so the exported kcgmm target needs no extra find_dependency.
find_path(KCGMM_OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_library(KCGMM_OPENVDB_LIBRARY openvdb REQUIRED)
find_library(KCGMM_TBB_LIBRARY tbb REQUIRED)
find_library(KCGMM_IMATH_LIBRARY NAMES Imath Imath-3_1 REQUIRED)
target_include_directories(kcgmm SYSTEM PRIVATE ${KCGMM_OPENVDB_INCLUDE_DIR})
target_link_libraries(kcgmm PRIVATE ${KCGMM_OPENVDB_LIBRARY} ${KCGMM_TBB_LIBRARY} ${KCGMM_IMATH_LIBRARY})
if(TARGET vdb_test)
  # The test writes its .vdb files with the OpenVDB API itself.
  target_include_directories(vdb_test SYSTEM PRIVATE ${KCGMM_OPENVDB_INCLUDE_DIR})
  target_link_libraries(vdb_test PRIVATE ${KCGMM_OPENVDB_LIBRARY} ${KCGMM_TBB_LIBRARY} ${KCGMM_IMATH_LIBRARY})
endif()
