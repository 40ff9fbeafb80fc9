#!/usr/bin/python3
"""Oscillation of the closed loop (operator, controller, robot interface) in case-study logs.

For every per-step log of a `sharc case-study` output folder (100 Hz with log_decimation 10), during
the task: the spectra of the operator's hand force and of the measured velocity (x, y; Hann windows of
5.12 s, half overlap, averaged over windows and trials). Prints per mode the band rms of the hand force
[N] and of the measured velocity [mm/s] in 0.2-2.5 Hz (where a delay mode of the hand-robot loop
would sit: the crossover K_h / D is 1-3 rad/s) and 2.5-3.5 Hz (the ripple), and the frequency of the
largest velocity peak. A loop that oscillates shows a narrow peak and a band rms well above the direct
interface's.

Usage: interface_oscillation.py DIR [DIR ...]
"""
import glob
import os
import sys

import numpy as np

FS = 100.0
N = 512


def spectra(path):
    d = np.genfromtxt(path, delimiter=",", skip_header=1, names=True)
    task = d["action"] >= 0
    if task.sum() < N:
        return None
    f = np.stack([d["hand_fx"][task], d["hand_fy"][task]])
    p = np.stack([d["x"][task], d["y"][task]])
    v = np.diff(p, axis=1) * FS * 1000.0  # [mm/s]
    w = np.hanning(N)
    out = []
    for sig in (f[:, 1:], v):
        acc = np.zeros(N // 2 + 1)
        k = 0
        for s in range(0, sig.shape[1] - N, N // 2):
            seg = sig[:, s:s + N]
            seg = seg - seg.mean(axis=1, keepdims=True)
            acc += (np.abs(np.fft.rfft(seg * w, axis=1)) ** 2).sum(axis=0)
            k += 1
        # one-sided power spectral density [unit^2 / Hz]
        out.append(2.0 * acc / max(k, 1) / (FS * (w ** 2).sum()))
    return out


def band(psd, freqs, lo, hi):
    m = (freqs >= lo) & (freqs < hi)
    return float(np.sqrt(psd[m].sum() * (freqs[1] - freqs[0])))


def main(dirs):
    freqs = np.fft.rfftfreq(N, 1.0 / FS)
    print(f"{'run':36s} {'mode':8s} {'F 0.2-2.5':>10s} {'F 2.5-3.5':>10s} {'v 0.2-2.5':>10s} {'v 2.5-3.5':>10s} {'v peak Hz':>9s}")
    for d in dirs:
        for mode in ("shared", "passive"):
            files = sorted(glob.glob(os.path.join(d, f"{mode}_u*_t*.csv")))
            files = [f for f in files if not f.endswith("_decisions.csv")]
            got = [s for s in (spectra(f) for f in files) if s is not None]
            if not got:
                continue
            pf = np.mean([g[0] for g in got], axis=0)
            pv = np.mean([g[1] for g in got], axis=0)
            m = (freqs >= 0.2) & (freqs < 8.0)
            peak = freqs[m][np.argmax(pv[m])]
            print(f"{os.path.basename(d.rstrip('/')):36s} {mode:8s} {band(pf, freqs, 0.2, 2.5):10.2f} "
                  f"{band(pf, freqs, 2.5, 3.5):10.2f} {band(pv, freqs, 0.2, 2.5):10.1f} "
                  f"{band(pv, freqs, 2.5, 3.5):10.1f} {peak:9.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
