# src/export: every .cpp here is in kcgmm_export, every _test.cpp a test.
kcgmm_add_concept(kcgmm_export)

# glTF through Debian's libtinygltf-dev (a shared library; its header needs no
# TINYGLTF_IMPLEMENTATION here). Linked by full path, like carve/ with OpenCV,
# so the exported kcgmm target needs no extra find_dependency.
find_path(KCGMM_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_library(KCGMM_TINYGLTF_LIBRARY tinygltf REQUIRED)
target_include_directories(kcgmm_export SYSTEM PRIVATE ${KCGMM_TINYGLTF_INCLUDE_DIR})
target_link_libraries(kcgmm_export PRIVATE ${KCGMM_TINYGLTF_LIBRARY})
if(TARGET export_test)
  # The test reads the glTF back with tinygltf itself.
  target_include_directories(export_test SYSTEM PRIVATE ${KCGMM_TINYGLTF_INCLUDE_DIR})
  target_link_libraries(export_test PRIVATE ${KCGMM_TINYGLTF_LIBRARY} GTest::gmock)
endif()

# ---------------------------------------------------------------------------
# The BVH and glTF exports read by standard readers: three.js's BVHLoader and
# GLTFLoader under Node (tests/export/bvh_three_test.mjs, gltf_three_test.mjs).
# Their npm package (three, pinned by tests/export/package-lock.json) is
# installed at test time by the export_node_modules fixture: `npm ci` into
# <build>/export-node. node and npm: the machine's or Debian's (apt-get install
# nodejs npm). Without them the tests are still registered and fail with the
# reason.
if(KCGMM_BUILD_TESTS)
  add_executable(kcgmm-export-fixture ${PROJECT_SOURCE_DIR}/tests/export/make_export_fixture.cpp)
  target_link_libraries(kcgmm-export-fixture PRIVATE kcgmm)
  find_program(KCGMM_NODE NAMES node nodejs)
  find_program(KCGMM_NPM NAMES npm)
  set(export_node_dir ${PROJECT_BINARY_DIR}/export-node)
  add_test(NAME export_node_modules
    COMMAND ${CMAKE_COMMAND} -DNPM=$<$<BOOL:${KCGMM_NPM}>:${KCGMM_NPM}> -DSOURCE=${PROJECT_SOURCE_DIR}/tests/export
            -DDEST=${export_node_dir} -P ${PROJECT_SOURCE_DIR}/tests/export/node_modules.cmake)
  set_tests_properties(export_node_modules PROPERTIES FIXTURES_SETUP export_node TIMEOUT 300)
  # C3D and the low-pass read back by Python from the specs and scipy.signal
  # (Debian's /usr/bin/python3 with python3-scipy).
  add_test(NAME export_biomech_python_test
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/export/biomech_formats_test.py
            --kcgmm $<TARGET_FILE:kcgmm-cli> --fixture $<TARGET_FILE:kcgmm-export-fixture>
            --work ${PROJECT_BINARY_DIR}/export_biomech_python_test
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(export_biomech_python_test PROPERTIES TIMEOUT 120)
  foreach(format bvh gltf)
    set(name export_${format}_three_test)
    if(KCGMM_NODE)
      add_test(NAME ${name}
        COMMAND ${KCGMM_NODE} ${PROJECT_SOURCE_DIR}/tests/export/${format}_three_test.mjs
                --kcgmm $<TARGET_FILE:kcgmm-cli> --fixture $<TARGET_FILE:kcgmm-export-fixture>
                --modules ${export_node_dir}/node_modules --work ${PROJECT_BINARY_DIR}/${name}
        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    else()
      add_test(NAME ${name}
        COMMAND ${CMAKE_COMMAND} "-DFAIL=${name}: node not found (Debian 12: apt-get install nodejs npm, see scripts/install-deps.sh)"
                -P ${PROJECT_SOURCE_DIR}/tests/export/node_modules.cmake)
    endif()
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED export_node TIMEOUT 120)
  endforeach()
endif()
