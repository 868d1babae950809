# src/synth/body: the synthetic body (MakeHuman mesh, BVH clips, multi-view
# silhouettes); every .cpp here is in kcgmm_synth, every _test.cpp a test.
kcgmm_add_concept(kcgmm_synth)
