#!/usr/bin/env python3
"""External-scan benchmark: scans that did not come from our simulator. The five MakeHuman bodies (OBJ exports
in decimetres) and Web3D's Jin humanoid (X3D, metres) are each fitted as a scanner's file on its own
(config/scan-only.yaml: imported, views rendered of it for photo-cloning, refined onto it), and scored by the
station against the same file (report.json fit.truth: the file is the truth; it has no skeleton, so the
truth's measurements are taken with the avatar's joints and what they compare is the surface). Writes every
figure per file to JSON and prints Markdown tables.

usage: tools/bench_external.py [--station build/release/station/station] [--config config/scan-only.yaml]
                               [--data ../shared/data] [--set key=value]... [--out build/external_bench.json]
"""
import argparse, json, os, shutil, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_chain import TOLERANCE_MM, data_dir, run_one  # noqa: E402

FILES = ["bodies/makehuman/mh_male_average.obj", "bodies/makehuman/mh_female_average.obj",
         "bodies/makehuman/mh_male_heavy_short.obj", "bodies/makehuman/mh_female_slim_tall.obj",
         "bodies/makehuman/mh_female_heavy.obj", "hanim/Jin_LOA4-V2SingleMesh.x3d"]


def file_sets(path):
    """The file as the scan, and the same file as the simulated booth's truth (a tiny rig nobody uses: the scan
    is the file; the booth only writes truth/reference.ply for the scoring)."""
    return [f"scan_import.path={path}", "sim.body.source=file", f"sim.body.path={path}", "sim.rig.photos=false",
            "sim.rig.width=64", "sim.rig.height=48"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--station", default="build/release/station/station")
    ap.add_argument("--config", default="config/scan-only.yaml")
    ap.add_argument("--data", default=None)
    ap.add_argument("--set", action="append", default=[], help="extra key=value passed to every station run")
    ap.add_argument("--out", default="build/external_bench.json")
    a = ap.parse_args()
    data = data_dir(a.data)
    work = tempfile.mkdtemp(prefix="station-external-")
    rows = {}
    try:
        for rel in FILES:
            path = os.path.join(data, rel)
            if not os.path.exists(path):
                print(f"skipped {rel}: not in {data}")
                continue
            name = os.path.basename(rel)
            rows[name] = run_one(a.station, a.config, os.path.join(work, name), file_sets(path) + a.set)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    json.dump({"config": a.config, "set": a.set, "files": rows}, open(a.out, "w"), indent=2)
    print("| scan file | avatar → scan mean / p95 | scan → avatar p95 (area) | outer p95 (area) | rest folds | "
          "walk worst frame | warnings |\n|---|---|---|---|---|---|---|")
    for name, r in rows.items():
        outer, rf, an = r.get("truth_to_avatar_outer") or {}, r.get("rest_folds") or {}, r.get("animation") or {}
        print(f"| {name} | {r['avatar_to_truth_mean_mm']:.2f} / {r['avatar_to_truth_p95_mm']:.1f} | "
              f"{r['truth_to_avatar_p95_mm']:.1f} ({r['truth_to_avatar_area_p95_mm']:.1f}) | "
              f"{outer.get('p95_mm', float('nan')):.1f} ({outer.get('area_p95_mm', float('nan')):.1f}) | "
              f"{rf.get('before', '')} → {rf.get('after', '')} | {an.get('worst_folded', '')} | "
              f"{len(r['warnings'])} |")
    names = [k for k in TOLERANCE_MM if any(k in r["measurement_error_mm"] for r in rows.values())]
    print("\nmeasurements: avatar − the scan file measured the same way with the avatar's joints (mm; ISO 20685-1 "
          "tolerance in brackets)\n\n| scan file | " + " | ".join(f"{k} ({TOLERANCE_MM[k]})" for k in names) +
          " |\n|" + "---|" * (len(names) + 1))
    within = {k: 0 for k in names}
    for name, r in rows.items():
        m = r["measurement_error_mm"]
        for k in names:
            within[k] += k in m and abs(m[k]) <= TOLERANCE_MM[k]
        print(f"| {name} | " + " | ".join(f"{m[k]:+.1f}" if k in m else "" for k in names) + " |")
    print("| within | " + " | ".join(f"{within[k]}/{len(rows)}" for k in names) + " |")
    for name, r in rows.items():
        for w in r["warnings"]:
            print(f"{name}: {w}")
    print(f"(mm) wrote {a.out}")


if __name__ == "__main__":
    main()
