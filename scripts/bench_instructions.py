#!/usr/bin/env python3
"""Instructions per Controller::update(), counted by callgrind, for one or more builds.

    scripts/bench_instructions.py OLD/bin/sharc_update_cycles NEW/bin/sharc_update_cycles \
        [--targets 8 16] [--rule belief] [--steps 20000]

Each build runs the same closed loop as BM_ControllerUpdate for a fixed number of steps
(bench/cycles/update_cycles.cpp); callgrind counts the instructions (Ir) of the timed loop alone.
The count does not move with the machine's load, so it compares builds where times cannot; it is a
count of the 4-wide (AVX2) kernels, since valgrind does not run AVX-512. The first build is the
reference; the digest column says whether two builds commanded the same poses and selections.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile


def count(binary: str, targets: int, rule: str, steps: int) -> tuple[float, str]:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "callgrind.out")
        run = subprocess.run(["valgrind", "--tool=callgrind", "--toggle-collect=sharc::bench::*timed_updates*",
                              f"--callgrind-out-file={out}", binary, str(targets), rule, str(steps)],
                             capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError(f"{binary}: exit {run.returncode}: {run.stderr.strip()[-500:]}")
        collected = re.search(r"Collected : (\d+)", run.stderr)
        digest = re.search(r"digest ([0-9a-f]+)", run.stdout)
        if not collected or not digest:
            raise RuntimeError(f"{binary}: no instruction count or digest in its output")
        return int(collected.group(1)) / steps, digest.group(1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("binaries", nargs="+", help="sharc_update_cycles executables; the first is the reference")
    ap.add_argument("--targets", type=int, nargs="+", default=[8, 16])
    ap.add_argument("--rule", default="belief", choices=["belief", "paper"])
    ap.add_argument("--steps", type=int, default=20000)
    args = ap.parse_args()
    print("| build | targets | instructions per update() | against the reference | digest |")
    print("| --- | --- | --- | --- | --- |")
    for targets in args.targets:
        ref = None
        for b in args.binaries:
            try:
                ir, digest = count(b, targets, args.rule, args.steps)
            except RuntimeError as e:
                print(e, file=sys.stderr)
                return 1
            ref = ref or ir
            print(f"| {b} | {targets} | {ir:.0f} | {ir / ref:.3f}x | {digest} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
