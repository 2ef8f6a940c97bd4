# A tiny hazy-gloss set for the SLURM test (tests/cluster/slurm-test): 6 materials on a rocking
# blob under the Venice probe, small enough that a sharded preview run takes seconds.
#
#   apparatus plan-cluster tests/data/cluster/tiny-cluster.yaml --shards 3 --preview
apparatus: 1
name: tiny-cluster
title: Tiny cluster test set
seed: 12
stimuli:
  space:
    alpha_w: [0.0833, 0.1417, 0.2]
    ratio_n: [1/6, 4/6]
  material:
    model: hazy-gloss
    alpha_n: 0.0396
    alpha_w: alpha_w
    k_n: ratio_n * 0.95
    k_w: (1 - ratio_n) * 0.95
  shape: {kind: blob, seed: 3, detail: 3}
  lighting: {kind: envmap, envmap: assets/envmaps/venice.exr}
  animation: {kind: rock, amplitude_deg: 20, frames: 8, fps: 24}
  render: {size: [128, 128], noise: 1.0, max_spp: 256}
  tonemap: {kind: linear, exposure: set-percentile, percentile: 99.5, percentile_to: 0.9}
experiment:
  task: rating
  scales:
    - {name: glossy, left: matte, right: glossy}
    - {name: hazy, left: not hazy, right: hazy}
