# Every key of a rendered protocol, each set to a value other than its default where it can be.
apparatus: 1
name: rendered-every-key
title: Every key (rendered)
description: Used by the tests to check that every documented key is read.
seed: 42
stimuli:
  space:
    gain: {from: 0.5, to: 2, steps: 2}
    tilt: [10, 20]
    finish: [v-groove, measured]
    zip: [gain, tilt]
  define:
    base_k: 0.9
    half: base_k / 2
  material:
    model: haze-edit
    alpha_n: 0.03
    alpha_w: 0.15
    k_n: half
    k_w: half - 0.05
    fresnel: {eta: 0.2, k: 3.5}
    halo_gain: gain
  shape:
    kind: blob
    seed: 11
    bumpiness: 0.4
    detail: 4
    size_cm: 12
    rotate_deg: [tilt, 5, 0]
  lighting: {kind: procedural, preset: sky, rotate_deg: 30, intensity: 2}
  camera: {kind: perspective, fov_deg: 40, fill: 0.7, elevation_deg: 15, azimuth_deg: 10}
  animation: {kind: rock, frames: 24, fps: 30, amplitude_deg: 15}
  render: {size: [320, 240], noise: 1, min_spp: 8, max_spp: 256, max_depth: 6, filter: box, probe_table: off}
  tonemap: {kind: reinhard, exposure: 1.5, white_point: 8, png_bits: 16}
  manipulations:
    - {kind: halo-gain, gain: gain}
    - kind: flow-warp
      alpha: -0.5
      gamma: 1.2
      mask: file
      mask_file: files/pattern.png
      estimator: mls
    - kind: surface-flow
      operator: second-order
      alpha: -1
      beta: 2
      pattern: file
      pattern_file: files/pattern.png
      anchors: [[0.25, 0.5], [0.75, 0.5]]
      mix: 0.5
    - {kind: surface-flow, operator: first-order, gamma: 3, pattern: noise, pattern_scale: 0.2}
experiment:
  task: 2afc
  question: Which looks hazier?
  pairs: {kind: all-pairs, sides: random}
  correct: {choose: higher, variable: gain}
  presentation: sequential
  feedback: true
  repetitions: 3
  order: latin-square
  loop_animation: false
  blocks: {kind: variable, variable: finish, order: shuffle}
  practice: {trials: 2, selection: first, feedback: true}
  breaks: {every: 10, min_seconds: 5}
  durations: {fixation_ms: 250, presentation_ms: 1500, isi_ms: 400, response_window_ms: 3000, iti_ms: 300}
  keys: {left: "1", right: "2", next: enter}
  texts:
    instructions: Choose the hazier one.
    practice: Practice first.
    break: Rest.
    end: Done.
display:
  viewing_distance_cm: 70
  stimulus_deg: 12
  background: 0.25
  profile: files/display.yaml
  monitor: 1
  fullscreen: false
