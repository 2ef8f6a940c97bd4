# Flow-guided warping: can observers see the change in apparent shape?
#
# The seed's validation of flow-guided warping (section 2.1.2, Algorithm 1, Fig. 2.13, 2.15):
# participants compared an original image with a warped version and answered "In which of the
# two images does the object shape appear sharper?". Warping by alpha < 0 makes shape look
# sharper, alpha > 0 rounder; gamma biases the warp toward small or large features. The seed
# reports 86.6 % correct on synthetic images (12 subjects).
#
# Here the synthetic images are rendered blobs (still frames). To run the same study on
# photographs, replace the render blocks by a source of images and masks, e.g.
#   space:  {image: [pear.png, teapot.png], points: [...]}
#   source: {image: "photos/${image}", mask: "photos/masks/${image}"}
# (${name} inserts a space variable into a file name; files must exist in this folder).

apparatus: 1
name: warp-sharpness-2afc
title: Flow-guided warping, sharper-shape 2AFC
seed: 2013

stimuli:
  space:
    # Four different objects, crossed with the warps below.
    object: [1, 2, 3, 4]
    # The warps as explicit points: alpha in {-1, -0.5, -0.25, 0.25, 0.5, 1} at two scale
    # biases, plus the unwarped original (alpha = 0 is the identity whatever gamma). Three
    # magnitudes give a psychometric function of |alpha| something to fit.
    # 4 objects x 13 points = 52 stimuli.
    points:
      - {alpha: 0,     gamma: 0.3}
      - {alpha: -1,    gamma: 0.3}
      - {alpha: -0.5,  gamma: 0.3}
      - {alpha: -0.25, gamma: 0.3}
      - {alpha: 0.25,  gamma: 0.3}
      - {alpha: 0.5,   gamma: 0.3}
      - {alpha: 1,     gamma: 0.3}
      - {alpha: -1,    gamma: 0.7}
      - {alpha: -0.5,  gamma: 0.7}
      - {alpha: -0.25, gamma: 0.7}
      - {alpha: 0.25,  gamma: 0.7}
      - {alpha: 0.5,   gamma: 0.7}
      - {alpha: 1,     gamma: 0.7}

  material:
    model: hazy-gloss
    alpha_n: 0.0396
    alpha_w: 0.1125
    k_n: 0.6
    k_w: 0.35
  shape: {kind: blob, seed: object, bumpiness: 0.35}   # the blob's shape seed comes from the space
  lighting: {kind: envmap, envmap: assets/envmaps/forest.exr}
  camera: {kind: orthographic, fill: 0.85}
  animation: {kind: none}        # still images
  render: {size: 512, noise: 0.5, max_spp: 2048}
  tonemap: {kind: linear, exposure: set-percentile}

  # Image manipulations run in order on the rendered (or source) image.
  manipulations:
    - kind: flow-warp
      alpha: alpha               # signed warp magnitude from the space
      gamma: gamma               # scale-selection bias from the space
      mask: alpha                # warp only the object (the render's alpha mask)

experiment:
  task: 2afc
  question: In which of the two images does the object shape appear sharper?
  # Each warped image is paired with its original: the stimulus with the same coordinates
  # except alpha = 0 and gamma = 0.3 (here: the same object, unwarped).
  pairs:
    kind: reference
    reference: {alpha: 0, gamma: 0.3}
    sides: counterbalanced       # each pair once with the original on the left, once on the right
  # The expected answer: the member with the lower alpha looks sharper. Used for percent
  # correct and psychometric fits in the analysis, and for practice feedback.
  correct: {choose: lower, variable: alpha}
  presentation: side-by-side     # side-by-side | sequential
  feedback: false
  repetitions: 2                 # 48 pairs x 2 = 96 trials
  order: shuffle
  practice: {trials: 4, selection: random, feedback: true}
  breaks: {every: 48}
  durations: {fixation_ms: 500, presentation_ms: 0, response_window_ms: 0, iti_ms: 500}
  keys: {left: f, right: j, next: space}
  texts:
    instructions: |
      Two images of the same object appear side by side.
      Press F if the object's shape looks sharper in the left image, J if it looks sharper in
      the right image. Press space to start.
    end: Thank you! The session is complete.

display: {viewing_distance_cm: 57, stimulus_deg: 8, background: 0.5}
