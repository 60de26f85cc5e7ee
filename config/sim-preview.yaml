# Example for `station sim-preview --config config/sim-preview.yaml --out /tmp/preview`:
# the built-in visitor (no data file needed) in an 8-tower booth with a structured-light noise model.
sim:
  seed: 7
  body:
    source: builtin          # builtin | file | makehuman
    hair: true               # dark hair on the head top: the range heads lose it (holes on the head top)
    builtin:
      height: 1.70           # m
      arm_deg: 35            # A-pose
    pose:
      l_elbow: 20            # degrees of flexion (forearm forward)
      r_shoulder: -5         # degrees of abduction (negative lowers the arm)
  rig:
    preset: towers8x2        # none | towers4x2 | towers8x2 | turntable
    radius: 1.3              # m from the booth axis
    heights: [0.55, 1.35]    # m, one head per height on each tower
    width: 640
    height: 480
    hfov_deg: 58
    min_range: 0.4
    max_range: 3.0
    photo_width: 1280
    photo_height: 960
  noise:
    preset: structured-light # ideal | structured-light | tof | harsh
