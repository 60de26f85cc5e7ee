# A scanner's file on its own: no range head, no camera. The station imports the mesh (units, up axis and
# facing detected, placed in the H-Anim frame), renders stand-in photos of it for photo-cloning (the skeleton,
# posture and photo shape; photos/scan_*.png in the session), then refines the generic body onto the scan as
# a booth session does. The avatar's texture is the scan's colour (one skin tone when the file has no vertex
# colours). Point scan_import.path at your scanner's export (PLY, OBJ, STL, WRL, WRZ, X3D).
session:
  label: scanner file
scan_import:
  path: ../../shared/data/bodies/makehuman/mh_female_average.obj
  units: auto        # auto | m | dm | cm | mm | in
  up: auto           # auto | y | z
  facing: auto       # auto | +x | -x | +y | -y | +z | -z
capture:
  min_range_heads: 0   # no range heads: the scan comes from the file
fitting:
  refine:
    # A scanner's file is a whole, clean surface: four re-landing passes instead of two put more of the skin
    # the fold untangling moved back onto it (tools/bench_external.py, session 14: female_slim_tall thigh
    # +14.3 -> +7.4 mm, truth -> avatar per area 6.37 -> 5.84 mm; every MakeHuman file equal or better). On the
    # booth's fused scans with their holes the gain is mixed, so demo.yaml keeps two.
    reland_passes: 4
