# src/track: every .cpp here is in the library, every _test.cpp a test.
kcgmm_add_concept()
# quality.cpp's per-point loop vectorises like the E-step's (src/fit/CMakeLists.txt).
set_source_files_properties(quality.cpp TARGET_DIRECTORY kcgmm PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
