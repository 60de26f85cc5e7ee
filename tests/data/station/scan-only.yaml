# A third-party scan file and no camera: photo-cloning works from views rendered of the scan. The test sets
# scan_import.path and sim.body.path (the same MakeHuman file: the simulated booth only keeps the truth).
session:
  label: scan only
scan_import:
  path: set-by-the-test.obj
sim:
  body:
    source: file
    path: set-by-the-test.obj
  rig:
    preset: towers4x2
    width: 200
    height: 150
    photos: false
capture:
  min_range_heads: 0
report:
  render_width: 160
  render_height: 240
