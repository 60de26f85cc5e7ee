# A small simulated booth for the station tests: the built-in visitor, four towers of two heads at a low
# resolution, cameras at 640x480. Fast enough to run whole sessions many times under ASan.
session:
  label: test visitor
sim:
  seed: 11
  body:
    source: builtin
    builtin:
      height: 1.70
      arm_deg: 35
      grid: 0.02
  rig:
    preset: towers4x2
    width: 200
    height: 150
    photo_width: 640
    photo_height: 480
  noise:
    preset: structured-light
capture:
  frames_per_head: 1
fusion:
  voxel_size: 0.008
report:
  render_width: 160
  render_height: 240
