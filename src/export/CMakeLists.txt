# src/export: every .cpp here is in the library, every _test.cpp a test.
kcgmm_add_concept()

# glTF through Debian's libtinygltf-dev (a shared library; its header needs no
# TINYGLTF_IMPLEMENTATION here). Linked by full path, like carve/ with OpenCV,
# so the exported kcgmm target needs no extra find_dependency.
find_path(KCGMM_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_library(KCGMM_TINYGLTF_LIBRARY tinygltf REQUIRED)
target_include_directories(kcgmm SYSTEM PRIVATE ${KCGMM_TINYGLTF_INCLUDE_DIR})
target_link_libraries(kcgmm PRIVATE ${KCGMM_TINYGLTF_LIBRARY})
if(TARGET export_test)
  # The test reads the glTF back with tinygltf itself.
  target_include_directories(export_test SYSTEM PRIVATE ${KCGMM_TINYGLTF_INCLUDE_DIR})
  target_link_libraries(export_test PRIVATE ${KCGMM_TINYGLTF_LIBRARY} GTest::gmock)
endif()

