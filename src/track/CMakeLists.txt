# src/track: every .cpp here is in kcgmm_core, every _test.cpp a test.
kcgmm_add_concept(kcgmm_core)
# quality.cpp's per-point loop vectorises like the E-step's (src/fit/CMakeLists.txt).
set_source_files_properties(quality.cpp TARGET_DIRECTORY kcgmm_core PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
