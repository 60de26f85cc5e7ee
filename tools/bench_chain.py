#!/usr/bin/env python3
"""Whole-chain accuracy benchmark: one simulated session per MakeHuman body (capture, fusion, photo-cloning,
refinement, post-processing, measurement: the product as a booth runs it, not a stage fed a stand-in),
each scored by the station against the simulated truth (report.json fit.truth). Writes every figure per body
to JSON and prints a Markdown table. With --photo-only the same bodies are fitted from the photos alone
(fitting.refine.enabled=false) so the two stages can be compared.

usage: tools/bench_chain.py [--station build/release/station/station] [--config config/demo.yaml]
                            [--data ../shared/data] [--presets base,male_average,...] [--photo-only]
                            [--set key=value]... [--out build/chain_bench.json]
"""
import argparse, json, os, shutil, subprocess, sys, tempfile

PRESETS = ["base", "male_average", "female_average", "male_heavy_short", "female_slim_tall", "female_heavy"]
MEASURES = ["stature", "neck_girth", "chest_girth", "waist_girth", "hip_girth", "inseam", "shoulder_breadth"]
# Every measurement the station takes, with the ISO 20685-1 tolerance (mm): heights 4, large girths 9,
# the rest 5.
TOLERANCE_MM = {"stature": 4, "inseam": 4, "chest_girth": 9, "waist_girth": 9, "hip_girth": 9, "neck_girth": 5,
                "shoulder_breadth": 5, "thigh_girth": 5, "calf_girth": 5, "upper_arm_girth": 5, "arm_length": 5}


def data_dir(given):
    for d in [given, os.environ.get("STATION_DATA_DIR"), os.path.join(os.path.dirname(__file__), "..", "..",
                                                                        "shared", "data")]:
        if d and os.path.isdir(os.path.join(d, "bodies", "makehuman")):
            return os.path.abspath(d)
    sys.exit("bench_chain: no reference data: pass --data DIR or set STATION_DATA_DIR (the folder holding "
             "bodies/makehuman)")


def run_one(station, config, sessions, sets):
    cmd = [station, "run", config, "--sessions", sessions, "--events", "quiet"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"station run failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    sid = next(d for d in os.listdir(sessions) if os.path.isdir(os.path.join(sessions, d)))
    report = json.load(open(os.path.join(sessions, sid, "report.json")))
    fit = report["fit"]
    truth = fit.get("truth", {})
    row = {
        "avatar_to_truth_mean_mm": truth["avatar_to_truth"]["mean_mm"],
        "avatar_to_truth_p95_mm": truth["avatar_to_truth"]["p95_mm"],
        "truth_to_avatar_p95_mm": truth["truth_to_avatar"]["p95_mm"],
        "truth_to_avatar_area_p95_mm": truth["truth_to_avatar"].get("area_p95_mm"),
        "truth_to_avatar_outer": truth.get("truth_to_avatar_outer"),
        "avatar_to_truth_by_part": truth.get("avatar_to_truth_by_part"),
        "avatar_to_truth_observed": truth.get("avatar_to_truth_observed"),
        "avatar_to_truth_holes": truth.get("avatar_to_truth_holes"),
        "joints_mean_mm": truth.get("joints", {}).get("mean_mm"),
        "per_joint_mm": truth.get("joints", {}).get("per_joint_mm"),
        "joint_offset_mm": truth.get("joints", {}).get("offset_mm"),
        "measurement_error_mm": {k: v["error_mm"] for k, v in truth.get("measurements", {}).items()
                                 if isinstance(v, dict)},
        "measurement_error_truth_landmarks_mm": {k: v.get("error_truth_landmarks_mm")
                                                 for k, v in truth.get("measurements", {}).items()
                                                 if isinstance(v, dict)},
        "provenance": fit.get("provenance"),
        "photo_ms": fit.get("photo", {}).get("ms"),
        "refine_ms": fit.get("refine", {}).get("ms", {}).get("total"),
        "fit_s": fit.get("seconds"),
        "rest_folds": fit.get("post", {}).get("rest_folds"),
        "motion_folds": fit.get("post", {}).get("motion_folds"),
        "animation": {k: v for k, v in (report.get("animation") or {}).items() if k != "worst_frame_triangles"},
        "warnings": report.get("warnings", []),
    }
    return row


def common_arguments(ap):
    """The options every whole-chain benchmark takes (this one and tools/bench_repeat.py)."""
    ap.add_argument("--station", default="build/release/station/station")
    ap.add_argument("--config", default="config/demo.yaml")
    ap.add_argument("--data", default=None)
    ap.add_argument("--presets", default=",".join(PRESETS))
    ap.add_argument("--set", action="append", default=[], help="extra key=value passed to every station run")


def body_sets(makehuman_dir, preset):
    """The station options that put one MakeHuman preset in the simulated booth."""
    return ["sim.body.source=makehuman", f"sim.body.makehuman.preset={preset}",
            f"sim.body.makehuman.dir={makehuman_dir}"]


def main():
    ap = argparse.ArgumentParser()
    common_arguments(ap)
    ap.add_argument("--photo-only", action="store_true")
    ap.add_argument("--motion", default=None,
                    help="BVH the avatars play for the animation check (export.motion; default the built-in walk)")
    ap.add_argument("--out", default="build/chain_bench.json")
    a = ap.parse_args()
    mh = os.path.join(data_dir(a.data), "bodies", "makehuman")
    work = tempfile.mkdtemp(prefix="station-chain-")
    rows = {}
    try:
        for preset in a.presets.split(","):
            sets = body_sets(mh, preset)
            if a.photo_only:
                sets.append("fitting.refine.enabled=false")
            if a.motion:
                sets.append(f"export.motion={os.path.abspath(a.motion)}")
            sets += a.set
            rows[preset] = run_one(a.station, a.config, os.path.join(work, preset), sets)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    # Joint centres: the MakeHuman skeleton places its joints by its own conventions (e.g. its spine03 at the
    # back, its foot joint ahead of the H-Anim talocrural centre), a per-joint offset common to every body.
    # The error left once that offset (estimated on the OTHER bodies: leave-one-out) is removed is what the fit
    # gets wrong for this visitor.
    for preset, r in rows.items():
        others = [o["joint_offset_mm"] for p, o in rows.items() if p != preset and o["joint_offset_mm"]]
        mine = r["joint_offset_mm"]
        if not others or not mine:
            continue
        errs = []
        for j, v in mine.items():
            bias = [sum(o[j][k] for o in others if j in o) / len(others) for k in range(3)]
            errs.append(sum((v[k] - bias[k]) ** 2 for k in range(3)) ** 0.5)
        r["joints_bias_removed_mean_mm"] = sum(errs) / len(errs)
    result = {"config": a.config, "photo_only": a.photo_only, "set": a.set, "bodies": rows}
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    json.dump(result, open(a.out, "w"), indent=2)
    head = "| body | a→t mean | a→t p95 | observed mean / p95 | holes p95 | t→a p95 (area) | t→a outer p95 (area) | joints | joints −bias | scan % | " + " | ".join(MEASURES) + " | warnings |"
    print(head + "\n|" + "---|" * (head.count("|") - 1))
    for preset, r in rows.items():
        m = r["measurement_error_mm"]
        scan = 100 * (r["provenance"] or {}).get("scan", 0)
        obs, holes = r["avatar_to_truth_observed"] or {}, r["avatar_to_truth_holes"] or {}
        outer = r.get("truth_to_avatar_outer") or {}
        print(f"| {preset} | {r['avatar_to_truth_mean_mm']:.1f} | {r['avatar_to_truth_p95_mm']:.1f} | "
              f"{obs.get('mean_mm', float('nan')):.1f} / {obs.get('p95_mm', float('nan')):.1f} | "
              f"{holes.get('p95_mm', float('nan')):.1f} | {r['truth_to_avatar_p95_mm']:.1f} "
              f"({r['truth_to_avatar_area_p95_mm'] or float('nan'):.1f}) | "
              f"{outer.get('p95_mm', float('nan')):.1f} ({outer.get('area_p95_mm', float('nan')):.1f}) | "
              f"{r['joints_mean_mm'] or 0:.0f} | "
              f"{r.get('joints_bias_removed_mean_mm', float('nan')):.0f} | {scan:.0f} | " +
              " | ".join(f"{m[k]:+.0f}" if k in m else "" for k in MEASURES) + f" | {len(r['warnings'])} |")
    parts = list(next(iter(rows.values()))["avatar_to_truth_by_part"] or {})
    if parts:
        print("\navatar → truth p95 by body part (mm)\n\n| body | " + " | ".join(parts) + " |\n|" +
              "---|" * (len(parts) + 1))
        for preset, r in rows.items():
            by = r["avatar_to_truth_by_part"] or {}
            print(f"| {preset} | " + " | ".join(f"{by[p]['p95_mm']:.1f}" if p in by else "" for p in parts) + " |")
    print("\nstructure: default-pose triangles turned against the generic body's (post-processing before → after "
          "untangling); the avatar's folds the generic body does not make while playing the export motion\n\n"
          "| body | rest folds | motion | worst frame folds | frames folding |\n|---|---|---|---|---|")
    for preset, r in rows.items():
        rf, an = r.get("rest_folds") or {}, r.get("animation") or {}
        print(f"| {preset} | {rf.get('before', '')} → {rf.get('after', '')} | {an.get('motion', '')} | "
              f"{an.get('worst_folded', '')} | {an.get('frames_with_folds', '')} / {an.get('frames_checked', '')} |")
    names = [k for k in TOLERANCE_MM if any(k in r["measurement_error_mm"] for r in rows.values())]
    print("\nmeasurements: avatar − truth mesh measured the same way (mm; ISO 20685-1 tolerance in brackets); "
          "in brackets after each error the avatar's surface measured with the truth's joints\n\n| body | " +
          " | ".join(f"{k} ({TOLERANCE_MM[k]})" for k in names) + " |\n|" + "---|" * (len(names) + 1))
    within = {k: 0 for k in names}
    for preset, r in rows.items():
        m, lm = r["measurement_error_mm"], r.get("measurement_error_truth_landmarks_mm") or {}
        cells = []
        for k in names:
            if k not in m:
                cells.append("")
                continue
            within[k] += abs(m[k]) <= TOLERANCE_MM[k]
            cells.append(f"{m[k]:+.1f}" + (f" ({lm[k]:+.1f})" if lm.get(k) is not None else ""))
        print(f"| {preset} | " + " | ".join(cells) + " |")
    print("| within | " + " | ".join(f"{within[k]}/{len(rows)}" for k in names) + " |")
    print(f"(mm) wrote {a.out}")


if __name__ == "__main__":
    main()
