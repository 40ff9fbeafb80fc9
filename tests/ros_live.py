#!/usr/bin/python3
"""Live tuning and learned targets on a running session (started by ros_live.sh): sharc_sim_node with the
ideal plant and its simulated operator, and sharc_node with the rule model and targets.source: both.

Session 1, passive mode (pure admittance, M v' + D v = F - deadband):
  1. while the operator pushes toward a far goal, `dynparam set` changes D from 255 to 100 N s/m and
     back; the statuses, split by the D they report, make three phases, and in each the free-motion
     speed follows (|F| - deadband) / D within 5 % (median over the passive samples of the speed the push
     settles at, v + (M / D) v' along the motion);
  2. a refused value (damping_x = 0: D must be > 0) leaves D as it is, the refusal shows in ~status
     (live.changes_refused, live.last_refused naming admittance.damping[0]) and in the log, and
     `dynparam get` reports the value in force;
  3. at the goal, ~teach_target makes the measured position a learned candidate: ~status shows it
     (candidates[k].learned, learned.places promoted); ~save_targets writes ~targets_file.
Session 2, both nodes restarted with the same ~targets_file, shared mode:
  4. the learned place is a candidate from the start; the operator pushes toward it again and the
     controller selects it (intention estimation, Sec. 6); ~forget_targets removes it.
Prints the measured figures as one line ("figures: {...}") and exits non-zero on a failure."""

import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time

import rospy
import yaml
from rosgraph_msgs.msg import Log
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

DYNPARAM = "/usr/lib/dynamic_reconfigure/dynparam"  # Debian's python3-dynamic-reconfigure
PYTHON = "/usr/bin/python3"
# A reach of 0.9 m across the workspace box, so that both `dynparam set` (a second or more each on a
# loaded machine: the client is a Python program) fit into one push.
START = [0.35, -0.3, 0.45]
GOAL = [0.75, 0.5, 0.3]  # 0.32 m from the nearest given candidate
FIGURES = {}


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.statuses = []   # (monotonic, dict)
        self.sim = None
        self.logs = []       # (monotonic, level, text) from /sharc
        rospy.Subscriber("/sharc/status", String, self.on_status, queue_size=200)
        rospy.Subscriber("/sharc_sim/status", String, self.on_sim, queue_size=10)
        rospy.Subscriber("/rosout_agg", Log, self.on_log, queue_size=200)

    def on_status(self, msg):
        d = json.loads(msg.data)
        with self.lock:
            self.statuses.append((time.monotonic(), d))

    def on_sim(self, msg):
        with self.lock:
            self.sim = json.loads(msg.data)

    def on_log(self, m):
        if m.name == "/sharc":
            with self.lock:
                self.logs.append((time.monotonic(), m.level, m.msg))

    def reset(self):
        with self.lock:
            self.statuses, self.sim, self.logs = [], None, []

    def status(self):
        with self.lock:
            return self.statuses[-1][1] if self.statuses else None

    def between(self, t0, t1):
        with self.lock:
            return [s for t, s in self.statuses if t0 <= t <= t1]

    def wait(self, what, predicate, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self.lock:
                st = self.statuses[-1][1] if self.statuses else None
                sim = self.sim
            if st is not None and sim is not None and predicate(st, sim):
                return time.monotonic()
            time.sleep(0.005)
        raise AssertionError(f"timed out after {timeout} s waiting for {what}; last status: "
                             f"{json.dumps(self.status())[:600]}; last sim: {json.dumps(self.sim)}")


class Proc:
    def __init__(self, argv, log_path):
        self.log = open(log_path, "a")
        self.proc = subprocess.Popen(argv, stdout=self.log, stderr=subprocess.STDOUT)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(2)
            try:
                self.proc.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()


def dynparam(*args):
    r = subprocess.run([PYTHON, DYNPARAM, *args], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, f"dynparam {' '.join(args)} failed ({r.returncode}): {r.stderr.strip()}"
    return r.stdout


def service(name, kind, *args):
    rospy.wait_for_service(name, timeout=10.0)
    return rospy.ServiceProxy(name, kind)(*args)


def norm(v):
    return sum(x * x for x in v) ** 0.5


def dist(a, b):
    return norm([x - y for x, y in zip(a, b)])


def speed_ratios(statuses, damping, deadband):
    """Per passive sample (pure admittance, M v' + D v = F - deadband): the speed this push settles at,
    v + (M / D) v' along the motion, over (|F| - deadband) / D with D the value set; and the raw speed
    over (|F| - deadband) / D where the motion is quasi-static (|M v'| at most 10 % of the force)."""
    settled, quasi_static = [], []
    for s in statuses:
        if s["status"] != "ok" or s["mode"] != "passive" or s["saturated"]:
            continue
        f = norm(s["force_measured"]) - deadband
        v = s["velocity_command"]
        speed = norm(v)
        if f < 3.0 or speed < 0.01:
            continue
        a_along = sum(a * x for a, x in zip(s["acceleration_command"], v)) / speed
        settled.append((speed + s["mass"][0] / damping * a_along) * damping / f)
        if s["mass"][0] * norm(s["acceleration_command"]) <= 0.1 * f:
            quasi_static.append(speed * damping / f)
    return settled, quasi_static


def dynparam_start(*args):
    """`dynparam` in the background: its start-up (a second or more) overlaps the sampling."""
    return subprocess.Popen([PYTHON, DYNPARAM, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def dynparam_done(proc, what):
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, f"dynparam {what} failed ({proc.returncode}): {err.strip()}"


def set_damping_while_pushing(rec, d):
    """Starts `dynparam set` for D = d on every axis; returns once the loop uses it (~status "damping")."""
    t0 = time.monotonic()
    proc = dynparam_start("set", "/sharc", json.dumps({"damping_x": d, "damping_y": d, "damping_z": d}))
    rec.wait(f"damping {d} in force", lambda st, sim: all(x == d for x in st["damping"]), 15.0)
    dynparam_done(proc, f"set damping {d}")
    return time.monotonic() - t0


def phases(statuses, order):
    """Splits the statuses by the damping in force: consecutive runs of the values in `order`; statuses
    with another damping (M and D on their way) belong to none."""
    runs = [[] for _ in order]
    k = 0
    for s in statuses:
        d = s["damping"]
        if k + 1 < len(order) and all(x == order[k + 1] for x in d):
            k += 1
        if all(x == order[k] for x in d):
            runs[k].append(s)
    return runs


def check_phase(name, statuses, damping, deadband, min_samples=10):
    settled, quasi_static = speed_ratios(statuses, damping, deadband)
    assert len(settled) >= min_samples, (
        f"phase {name}: only {len(settled)} samples of passive motion of {len(statuses)}: " +
        "; ".join(f"{s['status']} {s['mode']} F {norm(s['force_measured']):.2f} v {norm(s['velocity_command']):.4f} "
                  f"saturated {s['saturated']}" for s in statuses))
    med = statistics.median(settled)
    FIGURES[f"settled_speed_over_F_by_D_{name}"] = round(med, 4)
    FIGURES[f"quasi_static_speed_over_F_by_D_{name}"] = (round(statistics.median(quasi_static), 4)
                                                         if quasi_static else None)
    FIGURES[f"samples_{name}"] = len(settled)
    assert abs(med - 1.0) <= 0.05, (f"phase {name} (D = {damping}): free-motion speed / ((|F| - deadband) / D) = "
                                     f"{med:.3f}, not within 5 %")


def start(args, rec, tag):
    rec.reset()
    log = os.path.join(args.workdir, f"{tag}.log")
    rospy.set_param("/sharc_sim/operator_target", GOAL)  # a list: the command line's _name:= takes scalars only
    rospy.set_param("/sharc_sim/start_position", START)
    sim = Proc([args.sim, "__name:=sharc_sim", f"_config:={args.config}", f"_overlay:={args.overlay}", "_plant:=ideal",
                "_operator_start_delay:=-1"], log)
    node = Proc([args.node, "__name:=sharc", f"_config:={args.config}", f"_overlay:={args.overlay}",
                 f"_model:={args.model}", f"_targets_file:={args.targets_file}"], log)
    rec.wait("sharc_node ok and commanding", lambda st, sim: st["status"] == "ok" and st["commanding"], 40.0)
    return [node, sim]


def stop(procs):
    for p in procs:
        p.stop()
    time.sleep(0.5)  # topics and services unregister


def session_live_and_teach(args, rec, deadband):
    procs = start(args, rec, "session1")
    try:
        st = rec.status()
        assert st["live"]["in_force"]["admittance.damping"] == [255.0, 255.0, 255.0], st["live"]
        dynparam("set", "/sharc", "shared", "false")
        rec.wait("passive mode", lambda st, sim: not st["shared"] and st["mode"] == "passive", 5.0)

        service("/sharc_sim/operator_enabled", SetBool, True)
        t_push = rec.wait("the operator pushing", lambda st, sim: norm(st["velocity_command"]) > 0.03, 15.0)
        time.sleep(0.3)
        FIGURES["set_100_s"] = round(set_damping_while_pushing(rec, 100.0), 3)
        FIGURES["set_255_s"] = round(set_damping_while_pushing(rec, 255.0), 3)
        time.sleep(0.6)
        assert rec.sim["distance_to_goal"] > 0.05, "the robot reached the goal before D was back: the test ran too slowly"
        runs = phases(rec.between(t_push, time.monotonic()), [255.0, 100.0, 255.0])
        for name, run, d in zip(["255_before", "100", "255_after"], runs, [255.0, 100.0, 255.0]):
            check_phase(name, run, d, deadband)

        # A refused value: D must be > 0. dynparam gets no error text; the node logs it and ~status says it.
        refused_before = rec.status()["live"]["changes_refused"]
        t_refuse = time.monotonic()
        dynparam("set", "/sharc", "damping_x", "0")
        rec.wait("the refusal in ~status", lambda st, sim: st["live"]["changes_refused"] == refused_before + 1, 5.0)
        st = rec.status()
        why = st["live"]["last_refused"] or ""
        assert "admittance.damping[0]" in why and "> 0" in why, f"refusal does not name the field and the bound: {why}"
        assert st["live"]["in_force"]["admittance.damping"] == [255.0, 255.0, 255.0], st["live"]["in_force"]
        assert all(s["damping"] == [255.0, 255.0, 255.0] for s in rec.between(t_refuse, time.monotonic())), \
            "the refused value changed the damping in force"
        got = yaml.safe_load(dynparam("get", "/sharc"))
        assert got["damping_x"] == 255.0, f"dynparam get reports damping_x {got['damping_x']}, not the value in force"
        with rec.lock:
            warned = [m for t, lvl, m in rec.logs if t >= t_refuse and lvl >= Log.WARN and "admittance.damping[0]" in m]
        assert warned, "the refusal was not logged"
        FIGURES["refusal"] = why

        # At the goal: teach it, then save.
        rec.wait("the robot at the goal", lambda st, sim: sim["distance_to_goal"] < 0.03 and
                 norm(st["velocity_command"]) < 0.01, 40.0)
        reply = service("/sharc/teach_target", Trigger)
        assert reply.success, f"~teach_target refused: {reply.message}"
        FIGURES["teach_reply"] = reply.message
        rec.wait("a learned candidate at the goal in ~status",
                 lambda st, sim: any(c["learned"] and dist(c["position"], GOAL) < 0.03 for c in st["candidates"]) and
                 any(p["promoted"] and dist(p["position"], GOAL) < 0.03 for p in st["learned"]["places"]), 2.0)
        reply = service("/sharc/save_targets", Trigger)
        assert reply.success, f"~save_targets refused: {reply.message}"
        with open(args.targets_file) as f:
            saved = yaml.safe_load(f)["targets"]
        near = [p for p in saved["learned"] if dist(p["position"], GOAL) < 0.03]
        assert saved["source"] == "both" and near, f"the saved file lacks the taught place: {saved}"
        FIGURES["saved_places"] = len(saved["learned"])
        service("/sharc_sim/operator_enabled", SetBool, False)
    finally:
        stop(procs)


def session_select(args, rec):
    procs = start(args, rec, "session2")
    try:
        st = rec.status()
        learned = [i for i, c in enumerate(st["candidates"]) if c["learned"] and dist(c["position"], GOAL) < 0.03]
        assert learned, f"the saved place is not a candidate after the restart: {st['candidates']}"
        k = learned[0]
        FIGURES["learned_candidate_index"] = k
        FIGURES["candidates"] = len(st["candidates"])
        assert st["shared"], "shared mode expected"
        t_on = time.monotonic()
        service("/sharc_sim/operator_enabled", SetBool, True)
        rec.wait(f"selection of the learned candidate {k}",
                 lambda st, sim: st["selected_target"] == k and st["mode"] in ("active", "guiding"), 30.0)
        FIGURES["select_learned_s"] = round(time.monotonic() - t_on, 3)
        service("/sharc_sim/operator_enabled", SetBool, False)
        reply = service("/sharc/forget_targets", Trigger)
        assert reply.success, reply.message
        rec.wait("no learned candidates after ~forget_targets",
                 lambda st, sim: not any(c["learned"] for c in st["candidates"]) and not st["learned"]["places"], 3.0)
    finally:
        stop(procs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True)
    ap.add_argument("--sim", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--overlay", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--workdir", required=True)
    args = ap.parse_args()
    args.targets_file = os.path.join(args.workdir, "learned_targets.yaml")
    with open(args.config) as f:
        deadband = float(yaml.safe_load(f)["wrench"]["force_deadband"])
    rospy.init_node("sharc_live_test", anonymous=True, disable_signals=True)
    rec = Recorder()
    failed = False
    try:
        session_live_and_teach(args, rec, deadband)
        session_select(args, rec)
    except AssertionError as e:
        print(f"FAILED: {e}")
        failed = True
    print("figures: " + json.dumps(FIGURES))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
