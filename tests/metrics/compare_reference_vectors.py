#!/usr/bin/env python3
"""Runs `masa metrics --json` on every pair of tests/metrics/data/expected.json and prints the
largest deviation from the reference implementations' values (used for docs/results/metrics.md).

    python3 tests/metrics/compare_reference_vectors.py build-metrics/apps/masa/masa
"""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "data")


def main():
    masa = sys.argv[1]
    exp = json.load(open(os.path.join(DATA, "expected.json")))
    worst = {"stoi": 0.0, "estoi": 0.0, "sdr": 0.0, "si_sdr": 0.0}
    env = dict(os.environ, MASA_PESQ="off")
    for p in exp["pairs"]:
        out = subprocess.run([masa, "metrics", "--ref", os.path.join(DATA, p["ref"]), "--deg", os.path.join(DATA, p["deg"]), "--json"],
                             capture_output=True, text=True, env=env, check=True).stdout
        got = json.loads(out)
        row = {"stoi": got["stoi"] - p["stoi"], "estoi": got["estoi"] - p["estoi"], "si_sdr": got["si_sdr_db"] - p["si_sdr"]}
        if "sdr" in p:
            row["sdr"] = got["sdr_db"] - p["sdr"]
        for k, v in row.items():
            worst[k] = max(worst[k], abs(v))
        print("%-24s STOI %.4f (%+.1e)  ESTOI %.4f (%+.1e)  SDR %7.2f (%+.1e)  SI-SDR %7.2f (%+.1e)" % (
            p["name"], got["stoi"], row["stoi"], got["estoi"], row["estoi"], got["sdr_db"], row.get("sdr", 0.0),
            got["si_sdr_db"], row["si_sdr"]))
    print("largest |difference|: " + ", ".join("%s %.2e" % kv for kv in worst.items()))


if __name__ == "__main__":
    main()
