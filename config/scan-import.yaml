# A third-party scan file as the range input, plus photos. Here the scan is a MakeHuman body file in
# decimetres (units detected from its height) and the photos come from simulated cameras looking at the same
# body, so the example runs without hardware. For a real booth, point scan_import.path at the scanner's
# export and list your cameras under capture.devices.
session:
  label: imported scan
scan_import:
  path: ../../shared/data/bodies/makehuman/mh_male_average.obj
  units: auto        # auto | m | dm | cm | mm | in
  up: auto           # auto | y | z
  facing: auto       # auto | +x | -x | +y | -y | +z | -z
sim:
  body:
    source: file
    path: ../../shared/data/bodies/makehuman/mh_male_average.obj
    units: auto
  rig:
    preset: towers4x2
capture:
  min_range_heads: 0   # no range heads: the scan comes from the file
  devices:
    - {id: body_front, driver: sim, kind: photo, width: 1280, height: 960, sim: {plate_frames: 1}}
    - {id: body_left, driver: sim, kind: photo, width: 1280, height: 960, sim: {plate_frames: 1}}
    - {id: body_right, driver: sim, kind: photo, width: 1280, height: 960, sim: {plate_frames: 1}}
    - {id: body_back, driver: sim, kind: photo, width: 1280, height: 960, sim: {plate_frames: 1}}
    - {id: face_front, driver: sim, kind: photo, width: 1280, height: 960, sim: {plate_frames: 1}}
    - {id: face_side, driver: sim, kind: photo, width: 1280, height: 960, sim: {plate_frames: 1}}
