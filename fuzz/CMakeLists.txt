# libFuzzer targets, one per reader (fuzz/README.md). Configured only with
# -DKCGMM_FUZZ=ON and clang (scripts/fuzz.sh), the library then built with
# -fsanitize=fuzzer-no-link,address,undefined.
function(kcgmm_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE kcgmm)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()
file(GLOB KCGMM_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source IN LISTS KCGMM_FUZZ_SOURCES)
  get_filename_component(name ${source} NAME_WE)
  kcgmm_add_fuzzer(${name} ${source})
endforeach()
# The frame formats read by extension: one program each from frame_target.cpp.
foreach(format npy ply xyz csv vdb)
  kcgmm_add_fuzzer(fuzz_${format} ${CMAKE_CURRENT_SOURCE_DIR}/frame_target.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE KCGMM_FUZZ_EXTENSION=".${format}")
endforeach()
