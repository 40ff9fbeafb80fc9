#!/usr/bin/env python3
"""sharc from Python in a minute: load the configuration and the classifier, replay the bundled sensor
stream through the controller (the C++ loop of `sharc replay`), and look at what it did.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/quickstart.py [--out out/quickstart.png]

With matplotlib installed it plots the commanded path, the operator force and the mode over time to a
PNG; without, it prints the same as a table.
"""

import argparse
import os

import numpy as np

import sharc


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join("out", "quickstart.png"), help="figure (with matplotlib)")
    args = parser.parse_args()

    config = sharc.Config.load(sharc.data_path("config/default.yaml"))  # or sharc.Config.from_dict({...})
    model = sharc.Model.default()                                         # models/default.json
    controller = sharc.Controller(config, model)
    stream = sharc.read_stream(sharc.data_path("data/sample_stream.csv"))  # a dict of numpy arrays

    # The stream was recorded under pure admittance, so its poses are not this controller's commands:
    # replay it as an ideal robot would follow (`sharc replay --pose command`).
    out = controller.replay(stream, pose="command")

    t, mode, status = out["t"], out["mode"], out["status"]
    summary = out["summary"]
    print(f"{model}\nreplayed {summary['rows']} cycles over {summary['seconds']:.2f} s: "
          f"{summary['rows_not_ok']} not OK, targets selected {summary['counters']['targets_selected']}, "
          f"reached {summary['counters']['targets_reached']}, {summary['mode_switches']} mode switches")
    print("time in each mode: " + ", ".join(
        f"{m.name.lower()} {np.count_nonzero(mode == m) / len(mode):.0%}" for m in sharc.Mode if np.any(mode == m)))
    print("statuses: " + ", ".join(
        f"{s.name.lower()} {np.count_nonzero(status == s)}" for s in sharc.Status if np.any(status == s)))
    path = out["position"]
    print(f"commanded path: {np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)):.3f} m, from "
          f"{np.round(path[0], 3).tolist()} to {np.round(path[-1], 3).tolist()}")
    candidates = config.to_dict()["targets"]["candidates"]
    for i in np.flatnonzero(out["reached_target"] >= 0):
        k = out["reached_target"][i]
        print(f"reached candidate {k} {candidates[k]} at t = {t[i]:.3f} s")

    force = np.linalg.norm(out["force"], axis=1)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("\nmatplotlib is not installed: the signals every 0.25 s instead of a figure")
        print(f"{'t [s]':>6} {'x [m]':>7} {'y [m]':>7} {'|F| [N]':>8} {'mode':>8} {'behaviour':>21} {'p(max)':>7}")
        step = max(1, int(round(0.25 / (t[1] - t[0]))))
        for i in range(0, len(t), step):
            p = out["posteriors"][i]
            print(f"{t[i]:6.2f} {path[i, 0]:7.3f} {path[i, 1]:7.3f} {force[i]:8.2f} {sharc.Mode(mode[i]).name.lower():>8} "
                  f"{sharc.Behaviour(out['behaviour'][i]).name.lower():>21} {p.max():7.2f}")
        return
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    axes[0].plot(t, path[:, 0], label="x")
    axes[0].plot(t, path[:, 1], label="y")
    axes[0].set_ylabel("commanded position [m]")
    axes[0].legend()
    axes[1].plot(t, force)
    axes[1].set_ylabel("operator force |F| [N]")
    axes[2].step(t, mode, where="post")
    axes[2].set_yticks([m.value for m in sharc.Mode], [m.name.lower() for m in sharc.Mode])
    axes[2].set_xlabel("t [s]")
    for i in np.flatnonzero(out["reached_target"] >= 0):
        for ax in axes:
            ax.axvline(t[i], color="grey", linestyle="--", linewidth=0.8)
        axes[0].annotate(f"candidate {out['reached_target'][i]} reached", (t[i], path[i, 0]), xytext=(5, -25),
                         textcoords="offset points", color="grey")
    axes[0].set_title("data/sample_stream.csv replayed by sharc.Controller (pose: command)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
