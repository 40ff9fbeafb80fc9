#!/usr/bin/python3
"""Table of scripts/compare_features.sh: per recogniser, mean and spread (max - min) over the seeds of the
held-out figures, on the protocol sessions (operator-made changes only) and spliced class blocks."""
import json
import sys

MODELS = [("paper3", "paper 3-25-C (3 inputs)"), ("memory", "memory, paper features (5)"),
          ("rich", "memory, rich inputs (10)")]
FIGURES = [("accuracy", "per sample %", 100), ("streamed_accuracy", "streamed %", 100),
           ("streamed_balanced_accuracy", "streamed balanced %", 100), ("ece", "ECE", 1),
           ("decision_latency_p50", "latency p50 s", 1), ("decision_latency_p90", "latency p90 s", 1),
           ("mode_switches_per_minute", "mode switches/min", 1)]


def main():
    out, seeds = sys.argv[1], sys.argv[2:]
    for train in ["blocks", "sessions", "spliced"]:
        print(f"\n## trained on the {train if train != 'spliced' else 'sessions, spliced 1-3 s'} of users 0-19")
        table(out, seeds, train)


def table(out, seeds, train):
    def figure(key, test, seed, fig):
        with open(f"{out}/seed{seed}/{train}.{key}.{test.split('-')[0]}.json") as f:
            j = json.load(f)
        v = (j["spliced"] if test == "blocks" else j).get(fig)
        return float("nan") if v is None else v

    for test, title in [("sessions", "protocol sessions, users 1000-1019 (operator-made changes only)"),
                        ("blocks-order", "class blocks in file order (no join inside a block), users 1000-1009"),
                        ("blocks", "spliced class blocks 1-3 s, users 1000-1009")]:
        print(f"\n{title}; mean over seeds {' '.join(seeds)} (spread max - min)\n")
        print("| recogniser | " + " | ".join(f[1] for f in FIGURES) + " |")
        print("|---" * (len(FIGURES) + 1) + "|")
        for key, name in MODELS:
            cells = []
            for fig, _, scale in FIGURES:
                vals = [scale * figure(key, test, s, fig) for s in seeds]
                mean = sum(vals) / len(vals)
                spread = max(vals) - min(vals)
                cells.append(f"{mean:.1f} ({spread:.1f})" if scale == 100 else f"{mean:.3g} ({spread:.2g})")
            print(f"| {name} | " + " | ".join(cells) + " |")
        print("\nstreamed % per seed: " + "; ".join(
            key + " " + " / ".join(f"{100 * figure(key, test, s, 'streamed_accuracy'):.1f}" for s in seeds)
            for key, _ in MODELS))


if __name__ == "__main__":
    main()
