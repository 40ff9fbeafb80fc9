#!/usr/bin/env python3
"""Compares sharc_bench builds in one session: alternating single runs, medians of per-round ratios.

    scripts/bench_compare.py OLD/bin/sharc_bench NEW/bin/sharc_bench [...] --filter REGEX [--rounds 10]

The first binary is the reference. On a shared machine, single times move by tens of percent from
minute to minute; alternating the builds round by round and taking the median of the per-round ratios
cancels most of that. A benchmark named ...PaperRule... is also compared with the reference's
benchmark of the same name without it (older builds had only one rule).
"""
import argparse
import json
import statistics
import subprocess
import sys


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("binaries", nargs="+", help="sharc_bench executables; the first is the reference")
    ap.add_argument("--filter", required=True, help="--benchmark_filter for every binary")
    ap.add_argument("--rounds", type=int, default=10)
    args = ap.parse_args()
    times = {b: {} for b in args.binaries}
    for _ in range(args.rounds):
        for b in args.binaries:
            run = subprocess.run([b, "--benchmark_filter=" + args.filter, "--benchmark_format=json"],
                                 capture_output=True, text=True)
            if run.returncode != 0:
                print(f"{b}: exit {run.returncode}: {run.stderr.strip()}", file=sys.stderr)
                return 1
            for bm in json.loads(run.stdout)["benchmarks"]:
                times[b].setdefault(bm["name"], []).append(bm["cpu_time"])
    ref = times[args.binaries[0]]
    for b in args.binaries:
        for name, t in times[b].items():
            line = f"{b}  {name}: median {statistics.median(t):.1f}, fastest {min(t):.1f} (CPU, {args.rounds} runs)"
            key = name if name in ref else name.replace("PaperRule", "")
            if b != args.binaries[0] and key in ref:
                ratios = [x / y for x, y in zip(t, ref[key])]
                line += f"; against the reference's {key}: median ratio {statistics.median(ratios):.3f}"
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
