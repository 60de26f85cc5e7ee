# The embedded default (`station run` with no config, and `make demo`): a simulated booth with the built-in
# visitor body, so no data file is needed. Eight towers of two structured-light range heads and six
# cameras; the visitor stands in an A-pose (arms 35 degrees from the body).
session:
  label: demo visitor
sim:
  seed: 7
  body:
    source: builtin
    hair: true
    builtin:
      height: 1.70
      arm_deg: 35
  rig:
    preset: towers8x2
  noise:
    preset: structured-light
capture:
  frames_per_head: 1
  plate_frames: 1
export:
  formats: [wrl, x3d, glb]
  motion: builtin
