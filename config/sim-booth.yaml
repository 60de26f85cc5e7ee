# A simulated booth with a reference body from ../shared/data/bodies/makehuman (MakeHuman, CC0): the
# default rig of eight towers with two structured-light heads each, six cameras, ground truth written to
# truth/ and the fit scored against it in the report. Needs the shared data (or $STATION_DATA_DIR).
session:
  label: makehuman male_average
sim:
  seed: 1
  body:
    source: makehuman
    makehuman:
      dir: ../../shared/data/bodies/makehuman   # relative to this file; empty = $STATION_DATA_DIR/bodies/makehuman
      preset: male_average
    pose:
      l_shoulder: -10
      r_elbow: 20
  rig:
    preset: towers8x2
  noise:
    preset: structured-light
capture:
  frames_per_head: 2
  plate_frames: 1
fusion:
  voxel_size: 0.004
export:
  motion: ../../shared/data/motion/cmu/cmu_60_12_salsa_lead_scaled.bvh
