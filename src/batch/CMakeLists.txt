# src/batch: manifests, the batch runner and the merged summary; every .cpp
# here is in kcgmm_batch, every _test.cpp a test.
kcgmm_add_concept(kcgmm_batch)
