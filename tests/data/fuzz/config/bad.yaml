capture:
  devices:
    - frames: 0
      pose: [a, .nan]
  other: &a {x: *a}
