#!/usr/bin/env python3
"""Memory and time of scoring long recordings (`masa metrics`, which `masa eval` shares its
scoring with): a reference and an enhanced stream of one scene, repeated to each length, scored
with the default --segment (300 s). Prints a Markdown table (docs/results/runtime.md).

    scripts/scoring_memory.py --ref REF.wav --deg DEG.wav [--lengths 60,600,3600] [--segment S] [--no-pesq]

Peak RSS is the child's ru_maxrss (it includes the few MB the forked Python had before exec).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from runtime_benchmark import make_input, wav_layout  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ref", required=True)
    ap.add_argument("--deg", required=True)
    ap.add_argument("--lengths", default="60,600,3600")
    ap.add_argument("--masa", default="build/apps/masa/masa")
    ap.add_argument("--no-pesq", action="store_true")
    ap.add_argument("--segment", help="passed to masa metrics (0: the whole file in one piece, as before)")
    a = ap.parse_args()
    ref, deg = wav_layout(a.ref), wav_layout(a.deg)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for s in [float(x) for x in a.lengths.split(",")]:
            r, d = os.path.join(work, "ref.wav"), os.path.join(work, "deg.wav")
            make_input(ref, s, r)
            make_input(deg, s, d)
            t0 = time.monotonic()
            cmd = [a.masa, "metrics", "--ref", r, "--deg", d, "--json"] + (["--no-pesq"] if a.no_pesq else []) + (
                ["--segment", a.segment] if a.segment else [])
            with open(os.path.join(work, "out.json"), "w+") as out, open(os.path.join(work, "err.txt"), "w+") as err:
                p = subprocess.Popen(cmd, stdout=out, stderr=err)
                _, status, ru = os.wait4(p.pid, 0)
                if os.waitstatus_to_exitcode(status) != 0:
                    err.seek(0)
                    sys.exit(f"masa metrics on {s:g} s: exit {os.waitstatus_to_exitcode(status)}\n{err.read()}")
                out.seek(0)
                j = json.load(out)
            rows.append({"seconds": s, "wall_s": time.monotonic() - t0, "cpu_s": ru.ru_utime + ru.ru_stime,
                         "peak_rss_mb": ru.ru_maxrss / 1024.0, "segments": len(j.get("segments", [])) or 1,
                         "stoi": j["stoi"], "sdr_db": j["sdr_db"]})
            os.remove(r)
            os.remove(d)
            print(f"{s:g} s done", file=sys.stderr)
    print("| length (s) | segments | peak RSS (MB) | CPU (s) | CPU-s per audio s | STOI | SDR (dB) |")
    print("|---|---|---|---|---|---|---|")
    for x in rows:
        print(f"| {x['seconds']:g} | {x['segments']} | {x['peak_rss_mb']:.1f} | {x['cpu_s']:.1f} | {x['cpu_s'] / x['seconds']:.4f} | "
              f"{x['stoi']:.4f} | {x['sdr_db']:.2f} |")
    return rows


if __name__ == "__main__":
    main()
