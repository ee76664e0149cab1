#!/usr/bin/env python3
"""Randomized localization benchmark for soundloc (docs/results/soundloc.md, "Randomized benchmark").

Scenes are drawn from a fixed seed, independently of the shipped presets: random shoebox rooms
(3-10 m, RT60 0.2-0.7 s), the array anywhere in the room at any yaw, one to four talkers at
random azimuth, elevation (-20..+35 deg), range (0.8-3 m) and level (+-6 dB), diffuse noise at
5-30 dB SNR and sensor noise. Two sweeps measure bias with one talker in an anechoic room:
elevation 0..35 deg at 1.5 m and range 0.8..3 m in the plane, each at 8 azimuths.

Each scene is made with `masa sim SPEC --out DIR` and scored by soundloc_eval (SoundLoc set, the
scene's own array; max_sources = the number of talkers, at least 2). Scores of a scene are those
of the track nearest each talker over the talker's active frames after the first 2 s.

  scripts/soundloc_benchmark.py [--build build] [--work DIR] [--scenes 60] [--seed 1] [-j 2]
                                [--param soundloc.P=V ...] [--markdown FILE] [--json FILE]

Exits 1 when an acceptance figure is missed (the figures are printed either way).
"""
import argparse
import concurrent.futures as cf
import json
import math
import os
import random
import statistics
import subprocess
import sys

VOICES = ["ru", "en", "es", "fr", "it"]  # soundloc learns nothing: any talker will do
ARRAY = "aira3"


def place(rng, room, arr, ranges, elev_range, taken, min_sep):
    """A talker position (azimuth, horizontal distance, height) inside the room, or None."""
    for _ in range(200):
        az = rng.uniform(-180.0, 180.0)
        if any(abs((az - t + 180.0) % 360.0 - 180.0) < min_sep for t in taken):
            continue
        r = rng.uniform(*ranges)
        el = rng.uniform(*elev_range)
        d, h = r * math.cos(math.radians(el)), r * math.sin(math.radians(el))
        # Room frame: the array's yaw turns the azimuth.
        a = math.radians(az + arr["yaw"])
        x, y, z = arr["pos"][0] + d * math.cos(a), arr["pos"][1] + d * math.sin(a), arr["pos"][2] + h
        if 0.3 <= x <= room[0] - 0.3 and 0.3 <= y <= room[1] - 0.3 and 0.3 <= z <= room[2] - 0.3:
            return az, d, h, el, r
    return None


def random_scene(index, seed):
    rng = random.Random(seed * 100003 + index)
    talkers = [1, 2, 2, 2, 3, 4, 4][index % 7]
    while True:
        room = [rng.uniform(3.0, 10.0), rng.uniform(3.0, 10.0), rng.uniform(2.5, 4.0)]
        arr = {"pos": [rng.uniform(0.5, room[0] - 0.5), rng.uniform(0.5, room[1] - 0.5), rng.uniform(0.7, min(1.6, room[2] - 0.5))],
               "yaw": rng.uniform(-180.0, 180.0)}
        placed, sources = [], []
        for k in range(talkers):
            p = place(rng, room, arr, (0.8, 3.0), (-20.0, 35.0), placed, 30.0)
            if p is None:
                break
            placed.append(p[0])
            az, d, h, el, r = p
            sources.append({"id": f"talker{k + 1}", "role": "target" if k == 0 else "interferer", "class": "speech",
                            "voice": VOICES[(index + k) % len(VOICES)], "azimuth": round(az, 2), "distance": round(d, 3),
                            "height": round(h, 3), "level_db": round(rng.uniform(-6.0, 6.0), 1),
                            "elevation_deg": el, "range_m": r})
        if len(sources) == talkers:
            break
    spec = {
        "description": f"soundloc benchmark scene {index} (seed {seed})",
        "seed": seed * 1000 + index,
        "duration_s": 14,
        "array": ARRAY,
        "array_position": [round(v, 3) for v in arr["pos"]],
        "array_yaw_deg": round(arr["yaw"], 2),
        "room": {"size": [round(v, 3) for v in room], "rt60": round(rng.uniform(0.2, 0.7), 3)},
        "noise": {"diffuse": {"type": rng.choice(["pink", "white"]), "snr_db": round(rng.uniform(5.0, 30.0), 1)},
                  "sensor_snr_db": round(rng.uniform(30.0, 50.0), 1)},
        "sources": sources,
    }
    return spec


def sweep_scene(kind, step, az):
    el, r = (step, 1.5) if kind == "elevation" else (0.0, step)
    d, h = r * math.cos(math.radians(el)), r * math.sin(math.radians(el))
    return {
        "description": f"soundloc {kind} sweep: {step} at azimuth {az}",
        "seed": 7,
        "duration_s": 8,
        "array": ARRAY,
        "array_position": [4.0, 4.0, 1.2],
        "room": {"size": [8.0, 8.0, 4.0], "anechoic": True},
        "noise": {"sensor_snr_db": 50},
        "sources": [{"id": "talker1", "role": "target", "class": "speech", "voice": "ru", "azimuth": az,
                     "distance": round(d, 4), "height": round(h, 4), "level_db": 0, "elevation_deg": el, "range_m": r}],
    }


def run_scene(args, name, spec):
    d = os.path.join(args.work, name)
    spec_file = d + ".yaml"
    sim_spec = json.loads(json.dumps(spec))
    for s in sim_spec["sources"]:
        s.pop("elevation_deg", None)
        s.pop("range_m", None)
    if not os.path.exists(os.path.join(d, "truth.json")):
        with open(spec_file, "w") as f:
            json.dump(sim_spec, f)  # JSON is YAML
        subprocess.run([os.path.join(args.build, "apps/masa/masa"), "sim", "--spec", spec_file, "--out", d, "--overwrite", "-q"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    cmd = [os.path.join(args.build, "tests/localization/soundloc_eval"), d, "--from", "2",
           "--param", f"soundloc.max_sources={max(2, len(spec['sources']))}"]
    for p in args.param:
        cmd += ["--param", p]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def pct(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(math.floor(p * (len(v) - 1) + 0.5)))] if v else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--work", default="/tmp/masa-soundloc-benchmark")
    ap.add_argument("--scenes", type=int, default=63)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("-j", type=int, default=2)
    ap.add_argument("--param", action="append", default=[])
    ap.add_argument("--no-sweeps", action="store_true")
    ap.add_argument("--markdown")
    ap.add_argument("--json")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)

    jobs = {f"random{i:03d}": random_scene(i, args.seed) for i in range(args.scenes)}
    if not args.no_sweeps:
        for el in [0, 10, 20, 30, 35]:
            for az in range(-180, 180, 45):
                jobs[f"elev{el:02d}_az{az + 180:03d}"] = sweep_scene("elevation", el, az + 22.5)
        for r in [0.8, 1.2, 1.5, 2.0, 3.0]:
            for az in range(-180, 180, 45):
                jobs[f"range{int(r * 10):02d}_az{az + 180:03d}"] = sweep_scene("range", r, az + 22.5)
    results = {}
    with cf.ThreadPoolExecutor(max_workers=args.j) as pool:
        futs = {pool.submit(run_scene, args, n, s): n for n, s in jobs.items()}
        for f in cf.as_completed(futs):
            n = futs[f]
            try:
                results[n] = f.result()
            except subprocess.CalledProcessError as e:
                sys.exit(f"{n}: {' '.join(e.cmd)} failed:\n{e.stderr}")

    rows = []  # per talker
    for n, spec in jobs.items():
        res = {s["id"]: s for s in results[n]["sources"]}
        for s in spec["sources"]:
            sc = res[s["id"]]
            rows.append({"scene": n, "talkers": len(spec["sources"]), "id": s["id"], "elevation": s["elevation_deg"],
                         "range": s["range_m"], "azimuth": s["azimuth"], "detection": sc["detection_rate"],
                         "mean_error": sc["mean_error_deg"], "median_error": sc["median_error_deg"],
                         "tracked_frames": sc.get("error_frames", 0)})
    summary, ok = {}, True
    lines = []

    def check(name, value, target, good):
        nonlocal ok
        ok &= good
        summary[name] = value
        lines.append(f"| {name} | {target} | {value:.3f} | {'met' if good else '**missed**'} |")

    lines += ["| figure | target | measured | |", "|---|---|---|---|"]
    rnd = [r for r in rows if r["scene"].startswith("random")]
    for k in [1, 2, 3, 4]:
        tgt = [r for r in rnd if r["talkers"] == k and r["id"] == "talker1"]
        allt = [r for r in rnd if r["talkers"] == k]
        if not tgt:
            continue
        errs = [r["mean_error"] for r in tgt if r["tracked_frames"] > 0]
        if k == 2:
            check("2 talkers: median over scenes of the target's mean error (deg)", statistics.median(errs), "≤ 1.0", statistics.median(errs) <= 1.0)
            check("2 talkers: 90th percentile of the target's mean error (deg)", pct(errs, 0.9), "≤ 3.0", pct(errs, 0.9) <= 3.0)
            det = statistics.mean(r["detection"] for r in tgt)
            check("2 talkers: target detection (mean over scenes)", det, "≥ 0.90", det >= 0.9)
        elif k == 4:
            det = statistics.mean(r["detection"] for r in allt)
            check("4 talkers: detection, mean over talkers and scenes", det, "≥ 0.85", det >= 0.85)
            worst = min(r["detection"] for r in allt)
            lines.append(f"| 4 talkers: worst talker's detection | (info) | {worst:.3f} | |")
        else:
            lines.append(f"| {k} talker(s): target mean error, median (deg) / detection | (info) | "
                         f"{statistics.median(errs):.3f} / {statistics.mean(r['detection'] for r in tgt):.3f} | |")
    for kind, key, steps, unit in [("elevation", "elev", [0, 10, 20, 30, 35], "°"), ("range", "range", [0.8, 1.2, 1.5, 2.0, 3.0], " m")]:
        if args.no_sweeps:
            break
        for st in steps:
            tag = f"{key}{st:02d}" if kind == "elevation" else f"{key}{int(st * 10):02d}"
            sel = [r for r in rows if r["scene"].startswith(tag + "_")]
            bias = statistics.mean(r["median_error"] for r in sel)
            worst = max(r["median_error"] for r in sel)
            check(f"{kind} sweep {st}{unit}: mean over 8 azimuths of the settled error (deg), worst {worst:.2f}", bias, "≤ 1.0", bias <= 1.0)
    table = "\n".join(lines)
    print(table)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(table + "\n")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": summary, "talkers": rows, "params": args.param, "seed": args.seed}, f, indent=1)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
