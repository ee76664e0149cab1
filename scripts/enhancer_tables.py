#!/usr/bin/env python3
"""Markdown tables of `masa-train eval-enhancer --json` results (docs/results/models.md):
overall and by scene kind, input beam and enhanced output.

    scripts/enhancer_tables.py NAME=FILE.json [NAME=FILE.json ...]
"""
import json
import sys

KINDS = [("speech0", "no speech interferer"), ("speech1", "1 speech interferer"), ("speech2", "2 speech interferers"),
         ("urban", "with an urban sound")]


def main() -> None:
    runs = []
    for arg in sys.argv[1:]:
        name, _, path = arg.partition("=")
        runs.append((name, json.load(open(path))))
    if not runs:
        raise SystemExit(__doc__)
    first = runs[0][1]["mean"]
    print("| model | SI-SDR (dB) | gain | STOI | gain |")
    print("|---|---|---|---|---|")
    print(f"| input beam | {first['si_sdr_in_db']:.2f} | | {first['stoi_in']:.3f} | |")
    for name, r in runs:
        m = r["mean"]
        print(f"| {name} | {m['si_sdr_out_db']:.2f} | **{m['si_sdr_gain_db']:+.2f}** | {m['stoi_out']:.3f} | **{m['stoi_gain']:+.3f}** |")
    print()
    head = " | ".join(f"{label} ({int(runs[0][1]['by_kind'][k]['examples'])})" for k, label in KINDS)
    print(f"| SI-SDR gain (dB) / STOI gain, by scene kind (scenes) | {head} |")
    print("|---|" + "---|" * len(KINDS))
    print("| input beam: SI-SDR / STOI | " + " | ".join(
        f"{runs[0][1]['by_kind'][k]['si_sdr_in_db']:.2f} / {runs[0][1]['by_kind'][k]['stoi_in']:.3f}" for k, _ in KINDS) + " |")
    for name, r in runs:
        cells = [f"{r['by_kind'][k]['si_sdr_gain_db']:+.2f} / {r['by_kind'][k]['stoi_gain']:+.3f}" for k, _ in KINDS]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
