# A template for a lab booth with real cameras through V4L2 and range heads through libcamera/USB.
# Those adapters are not part of this build yet (`station validate` says which drivers are missing);
# the file shows the shape of a real configuration.
session:
  label: lab capture
  sessions_dir: /var/lib/station/sessions
capture:
  frames_per_head: 3
  plate_frames: 2
  timeout_ms: 3000
  retries: 5
  min_range_heads: 6
  require_all_cameras: true
  devices:
    - {id: cam_front, driver: v4l2, kind: photo, width: 1920, height: 1080}
    - {id: cam_left, driver: v4l2, kind: photo, width: 1920, height: 1080}
    - {id: head_front_low, driver: usb, kind: range, width: 640, height: 480, fps: 30, minRangeM: 0.4, maxRangeM: 3.0}
fusion:
  voxel_size: 0.004
