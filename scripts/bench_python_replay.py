#!/usr/bin/env python3
"""Speed of sharc.Controller.replay from numpy against the C++ replay, on the same 10^6-cycle stream.

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python_replay.py [--rows 1000000] [--repetitions 3]

The stream is data/sample_stream.csv played forward and back (continuous positions, t = i * its period),
replayed with config/default.yaml, models/default.json and --pose command. File I/O is excluded from
both sides: the C++ side is sharc_bench's BM_ReplayCsv (io::replay, what `sharc replay` does between
reading its input and writing its output, the per-step table formatted into a discarding stream) and
BM_ReplayArrays (io::replay_into, the loop Controller.replay runs, writing arrays); the Python side times
Controller.replay(stream) alone, from numpy arrays to the dict of numpy arrays. sharc_bench reads the
same stream from a temporary CSV written with round-trip precision (SHARC_BENCH_STREAM). Rounds of the
two alternate, and the ratios are of medians: the machine is shared, so compare within one run.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import sharc

HERE = os.path.dirname(os.path.abspath(__file__))


def long_stream(rows):
    sample = sharc.read_stream(sharc.data_path("data/sample_stream.csv"))
    n = len(sample["t"])
    lap = np.arange(rows) // n
    k = np.arange(rows) % n
    idx = np.where(lap % 2 == 0, k, n - 1 - k)
    stream = {name: np.ascontiguousarray(values[idx]) for name, values in sample.items() if name != "t"}
    stream["t"] = np.arange(rows) * (sample["t"][1] - sample["t"][0])
    return stream


def write_csv(stream, path):
    names = ["t"] + [c for c in ("x", "y", "z", "fx", "fy", "fz") if c in stream]
    np.savetxt(path, np.column_stack([stream[c] for c in names]), delimiter=",", fmt="%.17g",
               header=",".join(names), comments="")


def cpp_times(bench, stream_csv, repetitions):
    env = dict(os.environ, SHARC_BENCH_STREAM=stream_csv)
    proc = subprocess.run([bench, "--benchmark_filter=^BM_Replay(Csv|Arrays)", "--benchmark_format=json",
                           f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=false"],
                          capture_output=True, text=True, env=env, check=True)
    times = {}
    for b in json.loads(proc.stdout)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        name = "/".join(p for p in b["run_name"].split("/") if p != "real_time")
        scale = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[b["time_unit"]]
        times.setdefault(name, []).append((b["real_time"] * scale, b["cpu_time"] * scale))
    return times


def python_times(stream, repetitions, reuse):
    """Controller.replay, into new arrays each time, or (reuse) into the previous result's (out=)."""
    model = sharc.Model.default()
    config = sharc.Config.load(sharc.data_path("config/default.yaml"))
    out, system = [], []
    previous = sharc.Controller(config, model).replay(stream, pose="command") if reuse else None
    for _ in range(repetitions):
        controller = sharc.Controller(config, model)
        usage = resource.getrusage(resource.RUSAGE_THREAD)
        wall, cpu = time.perf_counter(), time.thread_time()
        result = controller.replay(stream, pose="command", out=previous)
        out.append((time.perf_counter() - wall, time.thread_time() - cpu))
        system.append(resource.getrusage(resource.RUSAGE_THREAD).ru_stime - usage.ru_stime)
        assert result["summary"]["rows"] == len(stream["t"])
    return out, system


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1000000)
    parser.add_argument("--repetitions", type=int, default=3, help="replays per side and round")
    parser.add_argument("--rounds", type=int, default=2, help="alternating rounds of C++ and Python")
    parser.add_argument("--bench", default=os.path.join(HERE, "..", "build", "bin", "sharc_bench"))
    args = parser.parse_args()
    if not os.access(args.bench, os.X_OK):
        sys.exit(f"bench_python_replay: {args.bench} not found (cmake --build build --target sharc_bench)")
    stream = long_stream(args.rows)
    refs = ("BM_ReplayCsv", "BM_ReplayArrays/fresh:0", "BM_ReplayArrays/fresh:1")
    ours = ("python", "python_out")
    results = {k: [] for k in refs + ours}
    system = {k: [] for k in ours}
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "stream.csv")
        write_csv(stream, path)
        for _ in range(args.rounds):
            for name, values in cpp_times(args.bench, path, args.repetitions).items():
                results[name] += values
            for k in ours:
                times, sys_times = python_times(stream, args.repetitions, reuse=k == "python_out")
                results[k] += times
                system[k] += sys_times
    med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v)) for k, v in results.items()}
    print(f"{args.rows} cycles, {len(results['python'])} replays each (median wall / CPU seconds):")
    labels = {"BM_ReplayCsv": "C++ io::replay (sharc replay without file I/O)",
              "BM_ReplayArrays/fresh:0": "C++ io::replay_into, reused buffers",
              "BM_ReplayArrays/fresh:1": "C++ io::replay_into, fresh buffers",
              "python": "Python Controller.replay (new arrays)",
              "python_out": "Python Controller.replay(out=previous)"}
    for k in refs + ours:
        extra = f"  ({statistics.median(system[k]):.3f} s of it in the kernel)" if k in ours else ""
        print(f"  {labels[k]:48s} {med[k][0]:8.3f} s wall {med[k][1]:8.3f} s CPU{extra}")
    for k in ours:
        for ref in refs:
            print(f"  {k:10s} / {ref:24s} wall {med[k][0] / med[ref][0]:.3f}x, CPU {med[k][1] / med[ref][1]:.3f}x")

if __name__ == "__main__":
    main()
