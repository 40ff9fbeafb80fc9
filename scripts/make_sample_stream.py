#!/usr/bin/env python3
"""Writes data/sample_stream.csv: a short synthetic hand-guiding session for `sharc replay`.

A robot under pure admittance (M = 10 kg, D = 255 N s/m) is pulled by a simulated hand: a spring-damper
(stiffness 300 N/m, damping 40 N s/m) toward a minimum-jerk reference from the start pose to the first
default candidate target, with sensor noise. 0.5 s of rest first, so the controller can tare.
Deterministic (fixed seed); standard library only.
"""
import math
import random

random.seed(7)
dt = 0.002
start = (0.45, 0.0, 0.30)
goal = (0.55, 0.25, 0.30)
T_rest, T_move, T_hold = 0.5, 2.5, 1.0
M, D = 10.0, 255.0
k_hand, d_hand = 300.0, 40.0

x = list(start)
v = [0.0, 0.0, 0.0]
rows = []
t = 0.0
n = int((T_rest + T_move + T_hold) / dt)
for i in range(n):
    t = i * dt
    s = min(max((t - T_rest) / T_move, 0.0), 1.0)
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5          # minimum-jerk profile
    dmj = (30 * s**2 - 60 * s**3 + 30 * s**4) / T_move if 0.0 < s < 1.0 else 0.0
    ref = [start[k] + mj * (goal[k] - start[k]) for k in range(3)]
    vref = [dmj * (goal[k] - start[k]) for k in range(3)]
    if t < T_rest:
        f = [0.0, 0.0, 0.0]
    else:
        f = [k_hand * (ref[k] - x[k]) + d_hand * (vref[k] - v[k]) for k in range(3)]
    noise = [random.gauss(0.0, 0.1) for _ in range(3)]
    rows.append((t, *x, *(f[k] + noise[k] for k in range(3))))
    # pure admittance robot: M a + D v = f
    for k in range(3):
        a = (f[k] - D * v[k]) / M
        v[k] += a * dt
        x[k] += v[k] * dt

with open("data/sample_stream.csv", "w") as out:
    out.write("# synthetic hand-guiding stream written by scripts/make_sample_stream.py\n")
    out.write("t,x,y,z,fx,fy,fz\n")
    for r in rows:
        out.write(",".join(f"{c:.6f}" for c in r) + "\n")
print(f"wrote data/sample_stream.csv: {len(rows)} rows, final position {x[0]:.3f} {x[1]:.3f} {x[2]:.3f}")
