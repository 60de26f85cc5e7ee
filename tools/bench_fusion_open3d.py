#!/usr/bin/env python3
"""Open3D peer for the fusion benchmark (tests/bench/bench_fusion.cpp runs it; usable alone too).

Reads DIR/index.json written by the benchmark:
  {"voxel_size": 0.004, "truncation_voxels": 3, "repeats": 3,
   "bodies": [{"name": ..., "views": [{"depth": "body/head.png", "width": W, "height": H,
               "fx": .., "fy": .., "cx": .., "cy": .., "depth_scale": 0.001,
               "camera_from_world": [[4x4 row-major]]}, ...]}, ...]}
fuses every body with open3d.pipelines.integration.ScalableTSDFVolume (same frames, voxel size and
truncation), writes DIR/<name>_open3d.ply and DIR/open3d.json with the best wall times of `repeats` runs.
Our cameras put pixel (u, v)'s centre at u + 0.5; Open3D samples pixel centres at integers, so the
principal point is passed as cx - 0.5, cy - 0.5.
"""
import argparse
import json
import os
import sys
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", help="folder with index.json from the fusion benchmark")
    args = parser.parse_args()
    try:
        import numpy as np
        import open3d as o3d
    except ImportError as e:  # reported in the JSON so the benchmark can say why the peer is missing
        json.dump({"error": "open3d not importable: %s (apt-get install python3-open3d)" % e},
                  open(os.path.join(args.dir, "open3d.json"), "w"))
        return 0
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    index = json.load(open(os.path.join(args.dir, "index.json")))
    voxel = float(index["voxel_size"])
    trunc = voxel * float(index.get("truncation_voxels", 3))
    repeats = int(index.get("repeats", 3))
    out = {"version": o3d.__version__, "voxel_size": voxel, "sdf_trunc": trunc, "bodies": []}
    for body in index["bodies"]:
        frames = []
        for v in body["views"]:
            depth = o3d.io.read_image(os.path.join(args.dir, v["depth"]))
            colour = o3d.geometry.Image(np.zeros((v["height"], v["width"], 3), dtype=np.uint8))
            rgbd = o3d.geometry.RGBDImage.create_from_color_and_depth(
                colour, depth, depth_scale=1.0 / v["depth_scale"], depth_trunc=10.0,
                convert_rgb_to_intensity=False)
            intr = o3d.camera.PinholeCameraIntrinsic(v["width"], v["height"], v["fx"], v["fy"],
                                                     v["cx"] - 0.5, v["cy"] - 0.5)
            frames.append((rgbd, intr, np.array(v["camera_from_world"], dtype=np.float64)))
        best_int, best_ext, mesh = None, None, None
        for _ in range(repeats):
            vol = o3d.pipelines.integration.ScalableTSDFVolume(
                voxel_length=voxel, sdf_trunc=trunc,
                color_type=o3d.pipelines.integration.TSDFVolumeColorType.NoColor)
            t0 = time.perf_counter()
            for rgbd, intr, extr in frames:
                vol.integrate(rgbd, intr, extr)
            t1 = time.perf_counter()
            m = vol.extract_triangle_mesh()
            t2 = time.perf_counter()
            best_int = (t1 - t0) if best_int is None else min(best_int, t1 - t0)
            best_ext = (t2 - t1) if best_ext is None else min(best_ext, t2 - t1)
            mesh = m
        path = os.path.join(args.dir, body["name"] + "_open3d.ply")
        o3d.io.write_triangle_mesh(path, mesh, write_ascii=False)
        out["bodies"].append({"name": body["name"], "mesh": path, "seconds_integrate": best_int,
                              "seconds_extract": best_ext, "seconds": best_int + best_ext,
                              "vertices": len(mesh.vertices), "triangles": len(mesh.triangles)})
        print("open3d %s: %.3f s integrate + %.3f s extract, %d triangles"
              % (body["name"], best_int, best_ext, len(mesh.triangles)), file=sys.stderr)
    json.dump(out, open(os.path.join(args.dir, "open3d.json"), "w"), indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
