# src/track: every .cpp here is in the library, every _test.cpp a test.
kcgmm_add_concept()
