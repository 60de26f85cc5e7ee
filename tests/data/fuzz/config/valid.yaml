sim:
  seed: 4
  noise: {preset: tof, scale: 2.5}
capture:
  devices:
    - {driver: sim, frames: 3, pose: [1, 2, 3]}
