#!/usr/bin/python3
"""Writes the seed corpus of fuzz_core (tests/fuzz/corpus/core/): short scenarios in the byte language
of fuzz_core.cpp (its Op enum, in order), one per configuration of law x tank x prediction rule
(and a target source).

    /usr/bin/python3 tests/fuzz/make_core_seeds.py
"""
import pathlib

OPS = ["Update", "SetForce", "SetTorque", "SetDt", "SetSampleAge", "FaultBurst", "SetCandidates",
       "ClearCandidates", "DuplicateCandidates", "SelectTarget", "ClearTarget", "SetShared", "RequestTare",
       "Reset", "RobotFollow", "RobotLag", "RobotStop", "RobotJump", "LiveSet", "LiveBatch", "TeachTarget",
       "ForgetTargets", "AttachStore", "EditStore", "RobotDelay"]
# Indices into the live parameters (SHARC_LIVE_PARAMETERS, in order); LiveSet takes its byte modulo 18,
# and a byte of 15 modulo 16 picks a key that is not one, hence 33 for max_velocity.
LIVE_DAMPING, LIVE_MAX_VELOCITY, LIVE_MAX_ACCELERATION = 1, 33, 16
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
    "blocked": update(60) + force(1, 0.1) + update(20) + [OP["RobotStop"]] + update(255) + update(255)
    + [OP["RobotFollow"]] + force(1, 0.0) + update(150),
    "lag": [OP["RobotLag"]] + u16(0.2) + update(60) + force(2, -0.1) + update(200) + force(2, 0.0) + update(100),
    "nan_burst": update(60) + force(0, 0.05) + update(20) + [OP["FaultBurst"], 0, 1, 0, 100] + update(150),
    "dt_jump": update(60) + force(0, 0.1) + update(20) + [OP["SetDt"], 3] + u16(0.5) + update(2)
    + [OP["SetDt"], 0] + update(100),
    "tare_in_hold": update(60) + force(0, 0.9) + update(10) + force(0, 0.0) + [OP["RequestTare"]] + update(50)
    + [OP["RequestTare"]] + update(100),
    "jump_reset": update(60) + [OP["RobotJump"]] + point(0.2, 0.2, 0.2) + update(100) + [OP["Reset"]]
    + point(0.5, 0.5, 0.5) + update(100),
    # Live changes under a push: the speed limit halved, M and D scaled, the acceleration limit lowered.
    "live": update(60) + force(0, 0.1) + update(50) + [OP["LiveSet"], LIVE_MAX_VELOCITY, 2] + u16(0.25)
    + update(50) + [OP["LiveSet"], LIVE_DAMPING, 2, 1, 1] + u16(0.5) + update(50)
    + [OP["LiveBatch"]] + u16(0.3) + u16(0.6) + u16(0.9) + u16(0.5) + u16(0.4) + [0] + update(100)
    + [OP["LiveSet"], LIVE_MAX_ACCELERATION, 2] + u16(0.05) + update(100) + force(0, 0.0) + update(100),
    # Learned targets: two dwells, a taught place, an attached store edited, everything forgotten.
    "learned": update(60) + force(0, 0.1) + update(100) + force(0, 0.0) + update(100) + [OP["TeachTarget"]]
    + force(1, 0.1) + update(100) + force(1, 0.0) + update(100) + [OP["AttachStore"], 0]
    + [OP["EditStore"], 1, 1] + point(0.3, 0.7, 0.4) + update(100) + [OP["ForgetTargets"]] + update(50),
    # The lab arm's driver: the pose is the command of 0.28 s ago.
    "delay": [OP["RobotDelay"], 0] + update(60) + force(0, 0.3) + update(200) + force(0, 0.0) + update(150),
    # A blocked arm's tracking hold, then a pose far outside the box (a sensor fault), then free again.
    "far_jump": update(60) + force(0, 0.1) + update(50) + [OP["RobotStop"]] + update(255) + update(255)
    + [OP["RobotJump"], 3] + point(0.9, 0.5, 0.5) + update(20) + [OP["RobotFollow"]] + force(0, 0.0) + update(200),
    # The acceleration limit lowered to 2 % while a hard push heads for the +x wall, within its braking.
    "live_wall": update(60) + force(0, 0.6) + update(255) + update(50) + [OP["LiveSet"], LIVE_MAX_ACCELERATION, 2]
    + u16(0.01) + update(100) + force(0, 0.0) + update(100),
}
NEW = ("live", "learned", "delay", "far_jump", "live_wall")

out = pathlib.Path(__file__).resolve().parent / "corpus" / "core"
out.mkdir(parents=True, exist_ok=True)
for old in out.glob("*.bin"):
    old.unlink()
laws = ["constant", "duchaine", "lecours"]
for k in range(12):  # configure(): law = k % 3, tank = (k / 3) % 2, paper rule = (k / 6) % 2
    name = f"{laws[k % 3]}_tank{(k // 3) % 2}_{'paper' if (k // 6) % 2 else 'belief'}"
    for i, (scenario, ops) in enumerate(SCENARIOS.items()):
        if (i + k) % 3 and scenario not in ("push", "targets") + NEW:
            continue  # every scenario under some configurations, not all of them under all
        m = 1 | (2 if i % 2 else 0)  # shared on; rotation about x in every other scenario
        # targets.source given, learned or both (k / 24 % 3); the learned-target scenario with fast
        # learning (extra & 2) and never from given targets alone.
        source = (k + i) % 3 if scenario != "learned" else 1 + k % 2
        extra = 2 if scenario == "learned" else 0
        data = bytes([k + 24 * source, m, extra] + point(0.5, 0.5, 0.5) + ops)
        (out / f"{name}_{scenario}.bin").write_bytes(data)
print(len(list(out.glob("*.bin"))), "seeds in", out)
