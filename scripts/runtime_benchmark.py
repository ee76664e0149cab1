#!/usr/bin/env python3
"""CPU per audio second and peak memory of `masa run`, per set and recording length.

Inputs are cut from / repeated out of one scene's mixture (default: the `paper` scene that
`masa demo` caches) to each length, as 32-bit float WAVs. Every (set, length) is run --repeats
times, the sets and lengths interleaved so that a slow spell of the machine touches all of them
alike; CPU is user + system time of the child (getrusage), peak memory its maximum resident set.
Start-up (loading models, building the graph, the first blocks) is excluded by subtracting the
median CPU of the same set on a 1-s input: CPU per audio s = (cpu(L) - cpu(1 s)) / (L - 1 s).

    scripts/runtime_benchmark.py [--scene DIR] [--lengths 30,120,600] [--repeats 3]
        [--sets SoundLoc,Linear,...] [--masa build/apps/masa/masa] [--json FILE] > table.md
"""
import argparse
import json
import os
import platform
import statistics
import struct
import subprocess
import sys
import tempfile
import time


def wav_layout(path):
    """(fmt chunk bytes, offset and size of the data chunk, bytes per frame, rate) of a RIFF WAV."""
    with open(path, "rb") as f:
        riff = f.read(12)
        if riff[:4] != b"RIFF" or riff[8:12] != b"WAVE":
            sys.exit(f"{path}: not a RIFF WAV")
        fmt = data_at = data_size = None
        while True:
            head = f.read(8)
            if len(head) < 8:
                break
            cid, size = struct.unpack("<4sI", head)
            if cid == b"fmt ":
                fmt = f.read(size)
                f.seek(size & 1, 1)
            elif cid == b"data":
                data_at, data_size = f.tell(), size
                f.seek(size + (size & 1), 1)
            else:
                f.seek(size + (size & 1), 1)
    if fmt is None or data_at is None:
        sys.exit(f"{path}: no fmt or data chunk")
    rate = struct.unpack("<I", fmt[4:8])[0]
    align = struct.unpack("<H", fmt[12:14])[0]
    return path, fmt, data_at, data_size, align, rate


def make_input(src, seconds, out):
    """The source cut to, or repeated up to, `seconds` (copied in pieces: any length, little memory)."""
    path, fmt, data_at, data_size, align, rate = src
    want = int(round(seconds * rate)) * align
    with open(path, "rb") as f, open(out, "wb") as o:
        o.write(b"RIFF" + struct.pack("<I", 4 + 8 + len(fmt) + 8 + want) + b"WAVE")
        o.write(b"fmt " + struct.pack("<I", len(fmt)) + fmt)
        o.write(b"data" + struct.pack("<I", want))
        left = want
        while left > 0:
            f.seek(data_at)
            chunk_left = min(left, data_size)
            while chunk_left > 0:
                piece = f.read(min(chunk_left, 1 << 20))
                o.write(piece)
                chunk_left -= len(piece)
                left -= len(piece)


def run_once(masa, set_name, wav, out_dir):
    t0 = time.monotonic()
    p = subprocess.Popen([masa, "run", set_name, "--input", wav, "--out", out_dir, "--overwrite"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err = p.stderr.read().decode(errors="replace")
    _, status, ru = os.wait4(p.pid, 0)
    p.stderr.close()
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"masa run {set_name} {wav}: exit {code}\n{err}")
    # The child's own peak (VmHWM of its image, in the manifest): getrusage's maxrss would
    # include this Python process, whose pages the child had before exec.
    with open(os.path.join(out_dir, "manifest.json")) as f:
        m = json.load(f)
    # The agents' own time (the executor times every process() call, message callback and timer);
    # the rest is the runner: reading, recording, writing.
    agents_s = sum(a.get("process_total_s", 0.0) + a.get("callbacks_total_s", 0.0) for a in m["statistics"].values())
    return {"cpu_s": ru.ru_utime + ru.ru_stime, "rss_mb": m.get("peak_rss_mb"), "agents_s": agents_s,
            "wall_s": time.monotonic() - t0}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="runs/demo-paper/scene", help="scene directory whose mixture.wav is cut/repeated")
    ap.add_argument("--lengths", default="30,120,600", help="seconds, comma separated")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sets", default="SoundLoc,Linear,FrequencySelection,DOACorrection,DOACorrectionMix,FixedSteering")
    ap.add_argument("--masa", default="build/apps/masa/masa")
    ap.add_argument("--work", default=None, help="folder for the inputs and outputs (default: a temporary one)")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    lengths = [float(x) for x in a.lengths.split(",")]
    sets = a.sets.split(",")
    src = wav_layout(os.path.join(a.scene, "mixture.wav"))
    work = a.work or tempfile.mkdtemp(prefix="masa-runtime-bench-")
    os.makedirs(work, exist_ok=True)
    inputs = {}
    for s in [1.0] + lengths:
        path = os.path.join(work, f"input-{s:g}s.wav")
        if not os.path.exists(path):
            make_input(src, s, path)
        inputs[s] = path
    runs = {(st, s): [] for st in sets for s in inputs}
    for r in range(a.repeats):
        for s in inputs:
            for st in sets:
                runs[(st, s)].append(run_once(a.masa, st, inputs[s], os.path.join(work, f"out-{st}")))
        print(f"repeat {r + 1}/{a.repeats} done", file=sys.stderr)
    result = {"machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                          "load_average_at_end": os.getloadavg()},
              "scene": a.scene, "repeats": a.repeats, "rows": []}
    print(f"`scripts/runtime_benchmark.py --lengths {a.lengths} --repeats {a.repeats}` on `{a.scene}`"
          f" (medians of {a.repeats} interleaved runs; start-up = the set on a 1-s input, subtracted):\n")
    print("| set | start-up CPU (s) | " + " | ".join(f"CPU per audio s, {s:g} s" for s in lengths)
          + f" | of which the agents', {lengths[-1]:g} s | "
          + " | ".join(f"peak RSS (MB), {s:g} s" for s in lengths) + " |")
    print("|---|---|" + "---|" * (2 * len(lengths) + 1))
    for st in sets:
        start = statistics.median(x["cpu_s"] for x in runs[(st, 1.0)])
        per, rss = [], []
        for s in lengths:
            cpu = statistics.median(x["cpu_s"] for x in runs[(st, s)])
            per.append((cpu - start) / (s - 1.0))
            rss.append(statistics.median(x["rss_mb"] for x in runs[(st, s)]))
        longest = lengths[-1]
        agents = statistics.median(x["agents_s"] for x in runs[(st, longest)]) / longest
        result["rows"].append({"set": st, "startup_cpu_s": start, "lengths_s": lengths, "cpu_per_audio_s": per,
                               "agents_process_per_audio_s": agents, "peak_rss_mb": rss,
                               "runs": {f"{s:g}": runs[(st, s)] for s in inputs}})
        print(f"| {st} | {start:.3f} | " + " | ".join(f"{p:.4f}" for p in per) + f" | {agents:.4f} | "
              + " | ".join(f"{m:.1f}" for m in rss) + " |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
