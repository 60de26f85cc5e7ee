# small-booth.yaml with every camera dead from the start (sim fault disconnect_after: 0): the range heads
# scan the visitor, no camera gives a photo. Test StationSession.ABoothWhoseCamerasAllFailStillMakesTheAvatar.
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
  retries: 1
  retry_backoff_ms: 1
  devices:
    - {id: t0_low, driver: sim, kind: range}
    - {id: t0_high, driver: sim, kind: range}
    - {id: t1_low, driver: sim, kind: range}
    - {id: t1_high, driver: sim, kind: range}
    - {id: t2_low, driver: sim, kind: range}
    - {id: t2_high, driver: sim, kind: range}
    - {id: t3_low, driver: sim, kind: range}
    - {id: t3_high, driver: sim, kind: range}
    - {id: body_front, driver: sim, kind: photo, sim: {disconnect_after: 0}}
    - {id: body_left, driver: sim, kind: photo, sim: {disconnect_after: 0}}
    - {id: body_right, driver: sim, kind: photo, sim: {disconnect_after: 0}}
    - {id: body_back, driver: sim, kind: photo, sim: {disconnect_after: 0}}
    - {id: face_front, driver: sim, kind: photo, sim: {disconnect_after: 0}}
    - {id: face_side, driver: sim, kind: photo, sim: {disconnect_after: 0}}
fusion:
  voxel_size: 0.008
report:
  render_width: 160
  render_height: 240
