# src/vdb: the .vdb frame reader, its own library (kcgmm_vdb) so that core
# needs no OpenVDB; it registers with core's frame readers
# (kcgmm/vdb/vdb.hpp: register_vdb_frames). libopenvdb itself is in the module
# of openvdb/, opened on the first .vdb file (vdb.cpp).
kcgmm_add_concept(kcgmm_vdb)

find_path(KCGMM_OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_library(KCGMM_OPENVDB_LIBRARY openvdb REQUIRED)
find_library(KCGMM_TBB_LIBRARY tbb REQUIRED)
find_library(KCGMM_IMATH_LIBRARY NAMES Imath Imath-3_1 REQUIRED)
add_subdirectory(openvdb)
add_dependencies(kcgmm_vdb kcgmm_openvdb)
if(TARGET vdb_test)
  # The test writes its .vdb files with the OpenVDB API itself.
  target_include_directories(vdb_test SYSTEM PRIVATE ${KCGMM_OPENVDB_INCLUDE_DIR})
  target_link_libraries(vdb_test PRIVATE ${KCGMM_OPENVDB_LIBRARY} ${KCGMM_TBB_LIBRARY} ${KCGMM_IMATH_LIBRARY})
endif()
