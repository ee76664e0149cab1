#!/usr/bin/env python3
"""Markdown learning curve of a masa-train run folder (its log.jsonl): one row per validation,
with the mean training loss of the steps since the previous one.

    scripts/learning_curve.py RUN_DIR [--every N]
"""
import argparse
import json
import pathlib


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir", type=pathlib.Path)
    ap.add_argument("--every", type=int, default=1, help="print every Nth validation (the last one always)")
    a = ap.parse_args()
    rows, losses = [], []
    for line in (a.run_dir / "log.jsonl").read_text().splitlines():
        if not line.strip():
            continue
        j = json.loads(line)
        if "loss" in j:
            losses.append(j["loss"])
        elif "validation" in j:
            v = j["validation"]
            train = sum(losses) / len(losses) if losses else None
            losses = []
            rows.append((j["step"], j["wall_s"] / 60, j.get("audio_s", 0) / 3600, train, v["loss"],
                         v.get("si_sdr_in_db", float("nan")), v.get("si_sdr_out_db", float("nan"))))
    if not rows:
        raise SystemExit(f"{a.run_dir}/log.jsonl: no validation lines yet")
    best = min(rows, key=lambda r: r[4])
    print("| step | wall (min) | audio (h) | training loss | validation loss | validation SI-SDR in → out (dB) |")
    print("|---|---|---|---|---|---|")
    for i, r in enumerate(rows):
        if i % a.every and r is not rows[-1] and r is not best:
            continue
        mark = " **(best)**" if r is best else ""
        train = "—" if r[3] is None else f"{r[3]:.4f}"
        print(f"| {r[0]} | {r[1]:.1f} | {r[2]:.2f} | {train} | {r[4]:.4f}{mark} | {r[5]:.2f} → {r[6]:.2f} |")


if __name__ == "__main__":
    main()
