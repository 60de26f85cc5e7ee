#!/usr/bin/env python3
"""Whole-session benchmark: runs `station run CONFIG` N times on a simulated booth and writes, per stage,
the median wall time and the peak memory (from each session's report.json and stages/*.json) to a JSON
file, with a Markdown table on stdout.

usage: tools/bench_session.py [--station build/release/station/station] [--config config/demo.yaml]
                              [--runs 3] [--out build/session_bench.json]
"""
import argparse, json, os, shutil, statistics, subprocess, sys, tempfile, time

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--station", default="build/release/station/station")
    ap.add_argument("--config", default="config/demo.yaml")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default="build/session_bench.json")
    a = ap.parse_args()
    rows = []
    work = tempfile.mkdtemp(prefix="station-bench-")
    try:
        for r in range(a.runs):
            sessions = os.path.join(work, f"run{r}")
            t0 = time.monotonic()
            p = subprocess.run([a.station, "run", a.config, "--sessions", sessions, "--events", "quiet"],
                               capture_output=True, text=True)
            wall = time.monotonic() - t0
            if p.returncode != 0:
                sys.exit(f"station run failed ({p.returncode}):\n{p.stderr}")
            sid = next(d for d in os.listdir(sessions) if os.path.isdir(os.path.join(sessions, d)))
            sdir = os.path.join(sessions, sid)
            stage = lambda n: json.load(open(os.path.join(sdir, "stages", n + ".json")))
            cap, fuse, fit, exp = stage("capture"), stage("fuse"), stage("fit"), stage("export")
            refine = fit.get("refine", {})
            post = fit.get("post", {})
            rows.append({
                "capture_s": cap["seconds"],
                "fusion_s": fuse["seconds"],
                "photo_clone_s": fit.get("photo", {}).get("ms", 0) / 1000,
                "refine_s": refine.get("ms", {}).get("total", 0) / 1000,
                "post_s": post.get("ms", 0) / 1000,
                "fit_stage_s": fit["seconds"],
                "export_s": exp.get("export_ms", 0) / 1000,
                "previews_s": exp.get("previews_ms", 0) / 1000,
                "report_s": exp.get("report_ms", 0) / 1000,
                "export_stage_s": exp["seconds"],
                "frames_to_avatar_s": fuse["seconds"] + fit["seconds"] + exp.get("export_ms", 0) / 1000,
                "session_wall_s": wall,
                "peak_rss_mib": max(s["peak_rss_bytes"] for s in (cap, fuse, fit, exp)) / 2**20,
            })
    finally:
        shutil.rmtree(work, ignore_errors=True)
    median = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
    result = {"config": a.config, "runs": a.runs, "cpus": os.cpu_count(), "median": median, "runs_detail": rows}
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    json.dump(result, open(a.out, "w"), indent=2)
    print(f"| stage | median ({a.runs} runs) |\n|---|---|")
    for k, v in median.items():
        print(f"| {k} | {v:.3f} |")
    print(f"wrote {a.out}")

if __name__ == "__main__":
    main()
