# src/pipeline: footage to poses frame by frame (stages overlapped on threads)
# and the poses streamed out. Every .cpp here is in kcgmm_pipeline, every _test.cpp a test.
kcgmm_add_concept(kcgmm_pipeline)
