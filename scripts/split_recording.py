#!/usr/bin/python3
"""Cuts a labelled recording with one block of rows per class (the lab's intention_train.csv) into the
halves the simulator's calibration is judged by (docs/LEARNING.md, sections 3 and 5):

  first.csv             the first half of each class's rows (the calibration half)
  second.csv            the second half (the transfer half)
  second_spliced_S.csv  the second half cut into 1-3 s chunks per class (100-300 rows at 100 Hz),
                        shuffled with seed S, so the class changes every 1-3 s

Only the classes a Table 1 model knows are kept (opposite, coinciding, coinciding_deviation; the
recording's opposite_deviation has no simulated counterpart). Rows keep their order within a half.

  scripts/split_recording.py ../shared/data/prisma-iiwa/intention_train.csv build/real [--seeds 1 2 3]
  build/bin/sharc evaluate --model models/default.json --data build/real/second.csv --dt 0.01

Standard library only (Debian's /usr/bin/python3).
"""
import argparse
import csv
import os
import random

SHARED = ("coinciding", "opposite", "coinciding_deviation")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("recording")
    ap.add_argument("out_dir")
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3], help="seeds of the spliced streams")
    args = ap.parse_args()
    with open(args.recording, newline="") as f:
        rows = list(csv.DictReader(f))
    by_class = {}
    for r in rows:
        if r["label"] in SHARED:
            by_class.setdefault(r["label"], []).append(r)
    os.makedirs(args.out_dir, exist_ok=True)
    halves = {"first": {}, "second": {}}
    for label in SHARED:
        block = by_class.get(label, [])
        mid = len(block) // 2  # an odd count gives the extra row to the second half (as sharc does)
        halves["first"][label] = block[:mid]
        halves["second"][label] = block[mid:]

    def write(name, chunks):
        with open(os.path.join(args.out_dir, name), "w") as out:
            out.write("force_norm,angle,distance,label\n")
            for chunk in chunks:
                for r in chunk:
                    out.write(f"{r['force_norm']},{r['angle']},{r['distance']},{r['label']}\n")

    for half, blocks in halves.items():
        write(f"{half}.csv", [blocks[label] for label in SHARED])
    for seed in args.seeds:
        rng = random.Random(seed)
        chunks = []
        for label in SHARED:
            block = halves["second"][label]
            i = 0
            while i < len(block):
                n = rng.randint(100, 300)
                chunks.append(block[i:i + n])
                i += n
        rng.shuffle(chunks)
        write(f"second_spliced_{seed}.csv", chunks)


if __name__ == "__main__":
    main()
