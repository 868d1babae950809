# src/batch: manifests, the batch runner and the merged summary; every .cpp
# here is in the library, every _test.cpp a test.
kcgmm_add_concept()
