# src/io: every .cpp here is in kcgmm_core, every _test.cpp a test.
kcgmm_add_concept(kcgmm_core)
