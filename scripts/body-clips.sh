# The five body clips of data/mocap, sourced by scripts/body-accuracy.sh and scripts/rig-variants.sh
# (from the repository root): FILE[clip] its BVH, EXTRA[clip] more `kcgmm synth body` options, LABEL[clip]
# its name in tables, EVERY[clip] synth body's default --every (the clip's rate / 60 Hz, rounded).
M=data/mocap
declare -A FILE=(
  [walk]="$M/bandai-namco/dataset-2_walk_normal_001.bvh"
  [run]="$M/bandai-namco/dataset-2_run_normal_001.bvh"
  [kick]="$M/bandai-namco/dataset-1_kick_normal_001.bvh"
  [cmu131]="$M/cmu/131_02.bvh"
  [cmu01]="$M/cmu/01_01.bvh"
)
declare -A EXTRA=([cmu01]="--first 1")  # CMU 01_01's frame 0 is the converter's T-pose
declare -A LABEL=(
  [walk]="Bandai walk" [run]="Bandai run" [kick]="Bandai kick" [cmu131]="CMU 131_02" [cmu01]="CMU 01_01 (jumps, turns)"
)
declare -A EVERY=([walk]=1 [run]=1 [kick]=1 [cmu131]=2 [cmu01]=2)
