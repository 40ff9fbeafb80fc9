#!/usr/bin/python3
"""Writes the seed corpus of fuzz_core (tests/fuzz/corpus/core/): short scenarios in the byte language
of fuzz_core.cpp (its Op enum, in order), one per configuration of law x tank x prediction rule.

    /usr/bin/python3 tests/fuzz/make_core_seeds.py
"""
import pathlib

OPS = ["Update", "SetForce", "SetTorque", "SetDt", "SetSampleAge", "FaultBurst", "SetCandidates",
       "ClearCandidates", "DuplicateCandidates", "SelectTarget", "ClearTarget", "SetShared", "RequestTare",
       "Reset", "RobotFollow", "RobotLag", "RobotStop", "RobotJump"]
OP = {name: i for i, name in enumerate(OPS)}


def u16(x):  # x in [0, 1]
    v = round(x * 65535)
    return [v & 0xFF, v >> 8]


def value(x):  # x in [-1, 1] of the scale: the plain (selector >= 8) branch
    return [8] + u16((x + 1) / 2)


def point(a, b, c):  # fractions of the workspace box
    return u16(a) + u16(b) + u16(c)


def update(n):  # 1 + 4 n cycles
    return [OP["Update"], n]


def force(axis, x):  # x of 200 N
    return [OP["SetForce"], axis] + value(x)


SCENARIOS = {
    "push": update(60) + force(0, 0.1) + update(200) + force(0, 0.0) + update(100),
    "targets": [OP["SetCandidates"], 3, 1] + point(0.9, 0.5, 0.5) + [1] + point(0.1, 0.8, 0.5) + [1]
    + point(0.5, 0.1, 0.9) + update(60) + force(0, 0.05) + update(250) + force(0, 0.0) + update(250),
    "blocked": update(60) + force(1, 0.1) + update(20) + [OP["RobotStop"]] + update(100)
    + [OP["RobotFollow"]] + force(1, 0.0) + update(150),
    "lag": [OP["RobotLag"]] + u16(0.2) + update(60) + force(2, -0.1) + update(200) + force(2, 0.0) + update(100),
    "nan_burst": update(60) + force(0, 0.05) + update(20) + [OP["FaultBurst"], 0, 1, 0, 100] + update(150),
    "dt_jump": update(60) + force(0, 0.1) + update(20) + [OP["SetDt"], 3] + u16(0.5) + update(2)
    + [OP["SetDt"], 0] + update(100),
    "tare_in_hold": update(60) + force(0, 0.9) + update(10) + force(0, 0.0) + [OP["RequestTare"]] + update(50)
    + [OP["RequestTare"]] + update(100),
    "jump_reset": update(60) + [OP["RobotJump"]] + point(0.2, 0.2, 0.2) + update(100) + [OP["Reset"]]
    + point(0.5, 0.5, 0.5) + update(100),
}

out = pathlib.Path(__file__).resolve().parent / "corpus" / "core"
out.mkdir(parents=True, exist_ok=True)
for old in out.glob("*.bin"):
    old.unlink()
laws = ["constant", "duchaine", "lecours"]
for k in range(12):  # configure(): law = k % 3, tank = (k / 3) % 2, paper rule = (k / 6) % 2
    name = f"{laws[k % 3]}_tank{(k // 3) % 2}_{'paper' if (k // 6) % 2 else 'belief'}"
    for i, (scenario, ops) in enumerate(SCENARIOS.items()):
        if (i + k) % 3 and scenario not in ("push", "targets"):
            continue  # every scenario under some configurations, not all of them under all
        m = 1 | (2 if i % 2 else 0)  # shared on; rotation about x in every other scenario
        data = bytes([k, m, 0] + point(0.5, 0.5, 0.5) + ops)
        (out / f"{name}_{scenario}.bin").write_bytes(data)
print(len(list(out.glob("*.bin"))), "seeds in", out)
