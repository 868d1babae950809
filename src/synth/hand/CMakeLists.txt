# src/synth/hand: synthetic sequences of any model (voxelised poses) and the
# hand motions (wave, random, BVH clips); every .cpp here is in kcgmm_synth,
# every _test.cpp a test.
kcgmm_add_concept(kcgmm_synth)
