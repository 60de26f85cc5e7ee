#!/usr/bin/env python3
"""Repeatability benchmark: the same visitors scanned again, standing a little differently. Each MakeHuman
body goes through the whole chain (tools/bench_chain.py's session) in its reference stance and turned by one
degree either way about the vertical and leaning one degree forward (sim.body.pose.humanoid_root), as a
visitor stands on a second visit. A booth that gives a different neck girth for a one-degree turn cannot be
trusted with either: this prints, per measurement and body, the spread (largest minus smallest error over
the stances) and how many of all the runs fall within the ISO 20685-1 tolerance, and per body the worst
stance's surface figures next to the reference stance's. Writes every run's figures to JSON.

usage: tools/bench_repeat.py [--station build/release/station/station] [--config config/demo.yaml]
                             [--data ../shared/data] [--presets base,...] [--set key=value]...
                             [--out build/repeat_bench.json]
"""
import argparse, json, os, shutil, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_chain import TOLERANCE_MM, body_sets, common_arguments, data_dir, run_one  # noqa: E402

# name -> the whole body's rotation (Euler degrees about world X, Y, Z; empty: the reference stance).
STANCES = [("reference", None), ("turned +1 deg", "[0,1,0]"), ("turned -1 deg", "[0,-1,0]"),
           ("leaning 1 deg", "[1,0,0]")]
# Surface and joint figures per run: (label, how to read it from a bench_chain row).
FIGURES = [("observed p95", lambda r: (r["avatar_to_truth_observed"] or {}).get("p95_mm")),
           ("holes p95", lambda r: (r["avatar_to_truth_holes"] or {}).get("p95_mm")),
           ("t→a p95 (area)", lambda r: r["truth_to_avatar_area_p95_mm"]),
           ("hand p95", lambda r: ((r["avatar_to_truth_by_part"] or {}).get("hand") or {}).get("p95_mm")),
           ("joints", lambda r: r["joints_mean_mm"])]


def main():
    ap = argparse.ArgumentParser()
    common_arguments(ap)
    ap.add_argument("--out", default="build/repeat_bench.json")
    a = ap.parse_args()
    mh = os.path.join(data_dir(a.data), "bodies", "makehuman")
    presets = a.presets.split(",")
    work = tempfile.mkdtemp(prefix="station-repeat-")
    runs = {}  # stance -> preset -> row
    try:
        for stance, rotation in STANCES:
            runs[stance] = {}
            for preset in presets:
                sets = body_sets(mh, preset)
                if rotation:
                    sets.append(f"sim.body.pose.humanoid_root={rotation}")
                sets += a.set
                folder = os.path.join(work, f"{preset}-{len(runs)}")
                runs[stance][preset] = run_one(a.station, a.config, folder, sets)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    names = [k for k in TOLERANCE_MM if any(k in runs[s][p]["measurement_error_mm"] for s in runs for p in presets)]
    spread, within = {}, {}
    for k in names:
        spread[k], within[k] = {}, 0
        for p in presets:
            errors = [runs[s][p]["measurement_error_mm"][k] for s in runs if k in runs[s][p]["measurement_error_mm"]]
            spread[k][p] = max(errors) - min(errors) if errors else None
            within[k] += sum(abs(e) <= TOLERANCE_MM[k] for e in errors)
    total = len(runs) * len(presets)
    result = {"config": a.config, "set": a.set, "stances": {s: r for s, r in STANCES},
              "runs": runs, "measurement_spread_mm": spread, "measurements_within_tolerance": within,
              "runs_per_measurement": total}
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    json.dump(result, open(a.out, "w"), indent=2)
    print("measurements: spread of the error over the stances (largest − smallest, mm; ISO 20685-1 tolerance "
          "in brackets), and the runs within tolerance\n\n| measurement | " + " | ".join(presets) +
          " | mean spread | within |\n|" + "---|" * (len(presets) + 3))
    for k in names:
        cells = [f"{spread[k][p]:.1f}" if spread[k][p] is not None else "" for p in presets]
        values = [v for v in spread[k].values() if v is not None]
        print(f"| {k} ({TOLERANCE_MM[k]}) | " + " | ".join(cells) +
              f" | {sum(values) / max(1, len(values)):.1f} | {within[k]}/{total} |")
    print("\nsurface and joints per body: the reference stance, and the worst over the stances (mm)\n\n| body | " +
          " | ".join(label for label, _ in FIGURES) + " |\n|" + "---|" * (len(FIGURES) + 1))
    for p in presets:
        cells = []
        for _, read in FIGURES:
            values = [read(runs[s][p]) for s in runs if read(runs[s][p]) is not None]
            ref = read(runs[STANCES[0][0]][p])
            cells.append(f"{ref:.1f} / {max(values):.1f}" if ref is not None and values else "")
        print(f"| {p} | " + " | ".join(cells) + " |")
    print(f"(mm) wrote {a.out}")


if __name__ == "__main__":
    main()
