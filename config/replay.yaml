# A recorded session played back as its devices (driver replay): run a session with capture.record: true,
# then point each device's replay.file at its recording (sessions/<id>/recordings/<device>.rec). The ids
# must be the recorded devices' ids; relative replay.file paths are taken from the working directory (run
# it from inside the recorded session's folder). This example replays two heads and two cameras.
session:
  label: replayed session
capture:
  min_range_heads: 1
  plate_frames: 1
  devices:
    - {id: t0_low, driver: replay, kind: range, width: 640, height: 480, replay: {file: recordings/t0_low.rec}}
    - {id: t4_low, driver: replay, kind: range, width: 640, height: 480, replay: {file: recordings/t4_low.rec}}
    - {id: body_front, driver: replay, kind: photo, width: 1280, height: 960, replay: {file: recordings/body_front.rec}}
    - {id: body_left, driver: replay, kind: photo, width: 1280, height: 960, replay: {file: recordings/body_left.rec}}
