# src/fit: every .cpp here is in kcgmm_core, every _test.cpp a test.
kcgmm_add_concept(kcgmm_core)
# The E-step's clamps (max, fast_exp) only vectorise on x86-64-v2 (SSE) when GCC
# may if-convert comparisons, i.e. without trapping math; no code here reads FP
# exception flags.
set_source_files_properties(e_step.cpp fast_exp.cpp TARGET_DIRECTORY kcgmm_core PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
