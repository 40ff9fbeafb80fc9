#!/usr/bin/python3
"""Hostile-integrator scenarios for sharc_node alone, on a private roscore started by
tests/ros_hardening.sh. A scripted robot (this file, rospy at 100 Hz; tests/ros_state_burst.cpp for the
10 kHz bursts) publishes the iiwa_stack state topics; a fresh sharc_node is started per scenario. Each
scenario asserts what is commanded and logged:
  start      no command before a valid start (all-zero orientations first), the first command is the
             measured pose, no jump after it; the status before any data says "waiting"
  frames     a pose or wrench in another frame, or a pose in millimetres, is refused naming the frame or
             the value: the node holds, commands nothing out of reach, recovers on valid input
  stamps     with arrival stamps, stale/future/jumping stamps are warned about (throttled) and counted;
             with sensor stamps (ros.stamp_policy: sensor) a delayed stream trips the watchdog and a
             future one is refused
  nan_flood  a wrench alternating NaN and valid every 10 ms: the log stays a few lines per second and
             names the field; speed and braking stay within the limits
  tare_holds a tare while pushing is refused (and nothing drifts afterwards), a tare with the hands off
             ends in the release check; during a protective stop ~force shows the push; refused
             selections and candidate sets are warned about; 100 ~set_shared toggles stay a few lines
  burst      pose and wrench at 10 kHz: no negative ages, no spurious holds, the speed plateau of a 10 N
             push, braking within the limit
Figures per scenario (command rate, max speed, max braking, log lines per second) are printed as one
JSON line ("figures: {...}"); the exit status is non-zero if any scenario failed (all are run)."""

import argparse
import json
import math
import os
import subprocess
import sys
import threading
import time

import rospy
from geometry_msgs.msg import Pose, PoseArray, PoseStamped, Vector3Stamped, WrenchStamped
from rosgraph_msgs.msg import Log
from std_msgs.msg import Int32, String
from std_srvs.srv import SetBool, Trigger

START = (0.5, 0.0, 0.45)
V_MAX = 0.25      # safety.max_velocity of config/default.yaml [m/s]
A_MAX = 3.0       # safety.max_acceleration [m/s^2]
DAMPING = 255.0   # admittance.damping [N s/m]
DEADBAND = 1.0    # wrench.force_deadband [N]
IDENTITY = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w


class Recorder:
    """Everything sharc_node publishes, with monotonic arrival times."""

    def __init__(self):
        self.lock = threading.Lock()
        self.reset()
        rospy.Subscriber("/iiwa/command/CartesianPose", PoseStamped, self.on_command, queue_size=10000,
                         tcp_nodelay=True)
        rospy.Subscriber("/sharc/status", String, self.on_status, queue_size=1000)
        rospy.Subscriber("/sharc/force", Vector3Stamped, self.on_force, queue_size=1000)
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=10000)

    def reset(self):
        with self.lock:
            self.commands = []   # (arrival, stamp [s], (x, y, z), (qx, qy, qz, qw))
            self.statuses = []   # (arrival, dict)
            self.forces = []     # (arrival, (x, y, z))
            self.logs = []       # (arrival, level, text) from /sharc

    def on_command(self, m):
        p, q = m.pose.position, m.pose.orientation
        with self.lock:
            self.commands.append((time.monotonic(), m.header.stamp.to_sec(), (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)))

    def on_status(self, m):
        d = json.loads(m.data)
        with self.lock:
            self.statuses.append((time.monotonic(), d))

    def on_force(self, m):
        with self.lock:
            self.forces.append((time.monotonic(), (m.vector.x, m.vector.y, m.vector.z)))

    def on_log(self, m):
        if m.name != "/sharc":
            return
        with self.lock:
            self.logs.append((time.monotonic(), m.level, m.msg))

    def status(self):
        with self.lock:
            return self.statuses[-1][1] if self.statuses else None

    def between(self, what, t0, t1=None):
        t1 = time.monotonic() if t1 is None else t1
        with self.lock:
            return [x for x in getattr(self, what) if t0 <= x[0] <= t1]

    def wait_status(self, what, predicate, timeout, since=None, soft=False):
        """Waits for a status (arrived after `since`, if given) for which predicate holds. On a timeout:
        raises, or with `soft` records a failed check and returns None (the scenario goes on)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                s = self.statuses[-1] if self.statuses else None
            if s is not None and (since is None or s[0] >= since) and predicate(s[1]):
                return time.monotonic()
            time.sleep(0.005)
        message = f"timed out after {timeout} s waiting for {what}; last status: {json.dumps(self.status())[:300]}"
        if soft:
            FAILURES.append(message)
            return None
        raise AssertionError(message)


class Robot:
    """The scripted robot: publishes pose and wrench at `rate` in a thread; every field can be set
    while it runs. With `ideal`, the pose follows the newest command once there is one."""

    def __init__(self, recorder):
        self.rec = recorder
        self.pose_pub = rospy.Publisher("/iiwa/state/CartesianPose", PoseStamped, queue_size=10, tcp_nodelay=True)
        self.wrench_pub = rospy.Publisher("/iiwa/state/CartesianWrench", WrenchStamped, queue_size=10,
                                          tcp_nodelay=True)
        self.rate = 100.0
        self.position = START
        self.orientation = IDENTITY
        self.pose_frame = "iiwa_link_0"
        self.wrench_frame = "iiwa_link_ee"
        self.force = lambda k: (0.0, 0.0, 0.0)   # k: message number
        self.stamp = lambda now, k: now          # header stamp [s]; None: unset (0)
        self.ideal = True
        self.running = False
        self.thread = None

    def start(self):
        self.max_gap, self.t_last = 0.0, 0.0  # the longest pause between two publications [s]
        self.running = True
        self.thread = threading.Thread(target=self.loop, daemon=True)
        self.thread.start()

    def stop(self):
        self.running = False
        if self.thread:
            self.thread.join()

    def loop(self):
        p, w = PoseStamped(), WrenchStamped()
        k = 0
        t_next = time.monotonic()
        while self.running and not rospy.is_shutdown():
            t_next += 1.0 / self.rate
            position, orientation = self.position, self.orientation
            if self.ideal:
                with self.rec.lock:
                    if self.rec.commands:
                        position, orientation = self.rec.commands[-1][2], self.rec.commands[-1][3]
            now = time.time()
            stamp = self.stamp(now, k)
            st = rospy.Time(0) if stamp is None else rospy.Time.from_sec(stamp)
            p.header.stamp, p.header.frame_id = st, self.pose_frame
            p.pose.position.x, p.pose.position.y, p.pose.position.z = position
            (p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w) = orientation
            w.header.stamp, w.header.frame_id = st, self.wrench_frame
            w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = self.force(k)
            self.pose_pub.publish(p)
            self.wrench_pub.publish(w)
            t_pub = time.monotonic()
            if k > 0:
                self.max_gap = max(self.max_gap, t_pub - self.t_last)
            self.t_last = t_pub
            k += 1
            time.sleep(max(0.0, t_next - time.monotonic()))


class Node:
    """One sharc_node process (node name /sharc) on the test's roscore."""

    def __init__(self, binary, config, overlay, logdir, tag):
        self.log = open(os.path.join(logdir, f"sharc_node_{tag}.log"), "w")
        self.proc = subprocess.Popen([binary, "__name:=sharc", f"_config:={config}", f"_overlay:={overlay}"],
                                     stdout=self.log, stderr=subprocess.STDOUT)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(2)  # SIGINT: ros::spin() returns, the node stops its threads
            try:
                self.proc.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()


def service(name, kind, *args):
    rospy.wait_for_service(name, timeout=10.0)
    return rospy.ServiceProxy(name, kind)(*args)


def motion(cmds):
    """Command rate (by header stamps), max speed, max acceleration and max braking (a cycle in which
    the speed fell) from finite differences of consecutive commands, and the largest step."""
    out = {"commands": len(cmds), "rate_hz": None, "max_speed_mps": 0.0, "max_accel_mps2": 0.0,
           "max_braking_mps2": 0.0, "max_step_m": 0.0}
    if len(cmds) < 3:
        return out
    out["rate_hz"] = round((len(cmds) - 1) / (cmds[-1][1] - cmds[0][1]), 2)
    v_prev = None
    for a, b in zip(cmds, cmds[1:]):
        dt = b[1] - a[1]
        step = math.dist(a[2], b[2])
        out["max_step_m"] = max(out["max_step_m"], step)
        if dt <= 0.0:
            continue
        v = [(bb - aa) / dt for aa, bb in zip(a[2], b[2])]
        speed = math.hypot(*v)
        out["max_speed_mps"] = max(out["max_speed_mps"], speed)
        if v_prev is not None:
            acc = math.dist(v, v_prev) / dt
            out["max_accel_mps2"] = max(out["max_accel_mps2"], acc)
            if speed < math.hypot(*v_prev):
                out["max_braking_mps2"] = max(out["max_braking_mps2"], acc)
        v_prev = v
    for k in ("max_speed_mps", "max_accel_mps2", "max_braking_mps2", "max_step_m"):
        out[k] = round(out[k], 5)
    return out


def log_rate(logs, t0, t1):
    """The largest number of /sharc log lines in any 1 s window within [t0, t1]."""
    times = [t for t, _, _ in logs if t0 <= t <= t1]
    best, j = 0, 0
    for i, t in enumerate(times):
        while times[j] < t - 1.0:
            j += 1
        best = max(best, i - j + 1)
    return best


FAILURES = []  # the current scenario's failed checks (all are made, then reported together)


def expect(condition, message):
    """A check that does not stop the scenario, so that one run shows every check that fails."""
    if not condition:
        FAILURES.append(message)
    return bool(condition)


def check_motion(m, where):
    expect(m["max_speed_mps"] <= V_MAX * 1.001, f"{where}: speed {m['max_speed_mps']} m/s above {V_MAX}")
    # 1 %: the command stamps are wall-clock reads next to the loop's monotonic ones.
    expect(m["max_braking_mps2"] <= A_MAX * 1.01, f"{where}: braking at {m['max_braking_mps2']} m/s^2 above {A_MAX}")


class Session:
    def __init__(self, args):
        self.args = args
        self.rec = Recorder()
        self.robot = Robot(self.rec)
        self.node = None

    def start_node(self, tag, overlay=None):
        self.rec.reset()
        self.node = Node(self.args.node, self.args.config, overlay or self.args.overlay, self.args.logdir, tag)
        self.rec.wait_status("the node's first status", lambda s: True, 20.0)

    def stop_node(self):
        self.robot.stop()
        if self.node:
            self.node.stop()
            self.node = None
        time.sleep(0.3)  # the node's topics and services unregister

    def robot_defaults(self):
        r = self.robot
        r.rate, r.position, r.orientation = 100.0, START, IDENTITY
        r.pose_frame, r.wrench_frame = "iiwa_link_0", "iiwa_link_ee"
        r.force = lambda k: (0.0, 0.0, 0.0)
        r.stamp = lambda now, k: now
        r.ideal = True

    def until_ok(self):
        self.robot_defaults()
        self.robot.start()
        return self.rec.wait_status("status ok", lambda s: s["status"] == "ok", 10.0)

    def warned(self, t0, *words, wait=0.0):
        """The warnings since t0 that contain every word; waits up to `wait` s for one (a flood gate may
        hold it back until its summary)."""
        deadline = time.monotonic() + wait
        while True:
            found = [text for t, level, text in self.rec.between("logs", t0) if level >= Log.WARN and
                     all(w in text for w in words)]
            if found or time.monotonic() >= deadline:
                return found
            time.sleep(0.02)

    # ---- scenarios ------------------------------------------------------------------------------
    def start(self, fig):
        self.start_node("start")
        first = self.rec.statuses[0][1]
        fig["status_before_data"] = first["status"]
        expect(first["status"] == "waiting", f"status before any data: {first['status']} (expected waiting)")
        expect(not first["commanding"], "commanding before any data")
        # The hostile integrator's first poses: position only, the orientation all zeros.
        self.robot_defaults()
        self.robot.orientation = (0.0, 0.0, 0.0, 0.0)
        self.robot.ideal = False
        t0 = time.monotonic()
        self.robot.start()
        time.sleep(1.5)
        s = self.rec.status()
        expect(not s["commanding"], "status says commanding before a valid pose")
        expect("unit quaternion" in (s.get("waiting_for") or ""), f"waiting_for: {s.get('waiting_for')}")
        expect(self.warned(t0, "pose", "unit quaternion"), "no warning names the orientation")
        # Then a unit quaternion, but the position in millimetres.
        t_mm = time.monotonic()
        self.robot.position = (500.0, 0.0, 450.0)
        self.robot.orientation = IDENTITY
        time.sleep(1.0)
        s = self.rec.status()
        expect(not s["commanding"], "status says commanding on a pose in millimetres")
        expect("millimetres" in (s.get("waiting_for") or ""), f"waiting_for: {s.get('waiting_for')}")
        expect(self.warned(t_mm, "pose", "millimetres"), "no warning names the position in millimetres")
        bad = self.rec.between("commands", t0)
        fig["commands_before_valid_pose"] = len(bad)
        expect(not bad, f"{len(bad)} commands before a valid pose, e.g. {bad[0][2] if bad else None}")
        self.robot.position = START
        # The first valid pose: the first command is that pose, no jump after it.
        t1 = time.monotonic()
        self.robot.orientation = IDENTITY
        self.robot.ideal = True
        self.rec.wait_status("commanding", lambda st: st["commanding"], 5.0)
        self.rec.wait_status("ok", lambda st: st["status"] == "ok", 5.0)  # hands off for the tare
        self.robot.force = lambda k: (0.0, 10.0, 0.0)
        time.sleep(1.0)
        cmds = self.rec.between("commands", t1)
        everything = self.rec.between("commands", t0)
        fig["max_command_distance_from_base_m"] = round(max((math.hypot(*c[2]) for c in everything), default=0.0), 4)
        expect(fig["max_command_distance_from_base_m"] < 1.4, "a command beyond the robot's reach")
        assert cmds, "no command after the valid pose"
        offset = math.dist(cmds[0][2], START)
        fig["first_command_offset_m"] = offset
        expect(offset < 1e-9, f"first command {cmds[0][2]} is {offset} m from the measured pose {START}")
        m = motion(cmds)
        fig.update(m)
        expect(m["max_step_m"] <= V_MAX * 0.01 * 1.05 + 1e-9, f"jump of {m['max_step_m']} m at the start")
        check_motion(m, "start")
        fig["log_lines_per_s"] = log_rate(self.rec.logs, t0, time.monotonic())

    def frames(self, fig):
        self.start_node("frames")
        t_ok = self.until_ok()
        t0 = time.monotonic()
        cases = [("wrench_frame", "world", "'world'"), ("pose_frame", "some_other_frame", "'some_other_frame'"),
                 ("pose_frame", "", "(unset)"), ("position", (500.0, 0.0, 450.0), "millimetres")]
        for field, value, word in cases:
            self.robot_defaults()
            if field == "position":
                self.robot.ideal = False
            setattr(self.robot, field, value)
            t = time.monotonic()
            self.rec.wait_status(f"a hold for {field} = {value!r}", lambda s: s["status"] == "invalid_input" and
                                 s.get("hold") is not None and word in s["hold"]["cause"], 2.0, soft=True)
            time.sleep(0.3)
            held = self.rec.between("commands", t + 0.2)
            assert held, f"{field} = {value!r}: commands stopped (a hold is still a command)"
            expect(max(math.dist(held[0][2], c[2]) for c in held) < 1e-3, f"{field} = {value!r}: not holding")
            expect(self.warned(t, word, wait=1.5), f"no warning names {word} for {field} = {value!r}")
            self.robot_defaults()
            self.rec.wait_status(f"recovery after {field}", lambda s: s["status"] == "ok", 2.0)
        cmds = self.rec.between("commands", t_ok)
        fig["max_command_distance_from_base_m"] = round(max(math.hypot(*c[2]) for c in cmds), 4)
        expect(fig["max_command_distance_from_base_m"] < 1.4, "a command beyond the robot's reach")
        fig.update(motion(cmds))
        check_motion(fig, "frames")
        fig["log_lines_per_s"] = log_rate(self.rec.logs, t0, time.monotonic())
        expect(fig["log_lines_per_s"] <= 10, f"{fig['log_lines_per_s']} log lines in one second")

    def stamps(self, fig):
        self.start_node("stamps_arrival")
        self.until_ok()
        t0 = time.monotonic()
        self.robot.stamp = lambda now, k: now - 10.0
        time.sleep(1.0)
        self.robot.stamp = lambda now, k: now + 10.0
        time.sleep(1.0)
        self.robot.stamp = lambda now, k: now + (3.0 if (k // 10) % 2 else -3.0)
        time.sleep(1.0)
        self.robot.stamp = lambda now, k: now
        time.sleep(0.3)
        s = self.rec.status()
        anomalies = s.get("input", {}).get("wrench", {}).get("stamp_anomalies", {"late": 0, "future": 0, "backwards": 0})
        fig["arrival_wrench_stamp_anomalies"] = anomalies
        for kind in ("late", "future", "backwards"):
            expect(anomalies[kind] > 0, f"{kind} stamps not counted: {anomalies}")
        for words in (("old at arrival",), ("ahead of the node's clock",), ("before the previous",)):
            expect(self.warned(t0, "header.stamp", *words), f"no warning about stamps {words[0]}")
        expect(s["status"] == "ok" and s["commanding"], "arrival stamps: anomalies must not stop the node")
        fig["arrival_log_lines_per_s"] = log_rate(self.rec.logs, t0, time.monotonic())
        expect(fig["arrival_log_lines_per_s"] <= 10, f"{fig['arrival_log_lines_per_s']} log lines in one second")
        self.stop_node()

        self.start_node("stamps_sensor", self.args.overlay_sensor)
        self.until_ok()
        t1 = time.monotonic()
        self.robot.stamp = lambda now, k: now - 0.5  # a delayed stream
        t_trip = self.rec.wait_status("the watchdog on 0.5 s old stamps",
                                      lambda s: s["watchdog"] and s["status"] == "stale_sensor", 2.0, soft=True)
        fig["sensor_delayed_trip_s"] = round(t_trip - t1, 3) if t_trip else None
        self.robot.stamp = lambda now, k: now + 10.0
        self.rec.wait_status("refusal of future stamps", lambda s: "ahead" in (s["input"]["wrench_refused"] or ""), 2.0,
                             soft=True)
        self.robot.stamp = lambda now, k: now
        self.rec.wait_status("recovery (released after the hands-off check)", lambda s: s["status"] == "ok", 3.0)
        fig["sensor_log_lines_per_s"] = log_rate(self.rec.logs, t1, time.monotonic())

    def nan_flood(self, fig):
        self.start_node("nan_flood")
        self.until_ok()
        t0 = time.monotonic()
        nan = float("nan")
        self.robot.force = lambda k: (nan, 10.0, 0.0) if k % 2 else (0.0, 10.0, 0.0)
        time.sleep(3.0)
        self.robot.force = lambda k: (0.0, 0.0, 0.0)
        time.sleep(1.0)
        t1 = time.monotonic()
        fig["log_lines_per_s"] = log_rate(self.rec.logs, t0, t1)
        fig["log_lines"] = len(self.rec.between("logs", t0, t1))
        cmds = self.rec.between("commands", t0, t1)
        expect(all(all(math.isfinite(x) for x in c[2]) for c in cmds), "a non-finite command")
        fig.update(motion(cmds))
        check_motion(fig, "nan_flood")
        expect(self.warned(t0, "wrench.force.x"), "no log line names wrench.force.x")
        expect(fig["log_lines_per_s"] <= 5, f"{fig['log_lines_per_s']} log lines in one second of the NaN flood")

    def tare_holds(self, fig):
        self.start_node("tare_holds")
        self.until_ok()
        t0 = time.monotonic()
        # A tare under a 10 N push that lasts through the tare window and the release check.
        self.robot.force = lambda k: (0.0, 10.0, 0.0)
        time.sleep(1.0)
        reply = service("/sharc/tare", Trigger)
        fig["tare_while_pushing"] = {"success": reply.success, "message": reply.message}
        time.sleep(0.8)
        self.robot.force = lambda k: (0.0, 0.0, 0.0)
        time.sleep(0.7)  # the admittance comes to rest (M / D = 39 ms)
        t_rest = time.monotonic()
        time.sleep(1.0)
        drift = motion(self.rec.between("commands", t_rest))["max_speed_mps"]
        fig["drift_after_letting_go_mps"] = drift
        expect(not reply.success and "refused" in reply.message, f"tare under a 10 N push: {reply.message!r}")
        expect(drift < 1e-4, f"the robot drifts at {drift} m/s after letting go")
        # Hands off: accepted, and it ends in the release check.
        t1 = time.monotonic()
        reply = service("/sharc/tare", Trigger)
        expect(reply.success, f"tare with the hands off refused: {reply.message}")
        self.rec.wait_status("taring", lambda s: s["status"] == "taring", 1.0, since=t1)
        self.rec.wait_status("ok after the tare", lambda s: s["status"] == "ok", 3.0, since=t1)
        seen = [d["status"] for _, d in self.rec.between("statuses", t1)]
        expect("awaiting_release" in seen, f"the tare went {' -> '.join(dict.fromkeys(seen))}: no release check")
        # A protective stop while the hand keeps pushing 10 N: ~force and ~status show the push.
        self.robot.force = lambda k: (0.0, 200.0, 0.0)
        self.rec.wait_status("protective stop", lambda s: s["status"] == "protective_stop", 2.0)
        self.robot.force = lambda k: (0.0, 10.0, 0.0)
        time.sleep(0.5)
        t2 = time.monotonic()
        time.sleep(0.3)
        s = self.rec.status()
        forces = [f[1][1] for f in self.rec.between("forces", t2)]
        fig["force_shown_in_hold_N"] = round(sum(forces) / len(forces), 3) if forces else None
        expect(s["status"] == "protective_stop", (f"status {s['status']} while pushing after a stop (the robot's "
                                                  f"longest pause between messages: {self.robot.max_gap:.3f} s)"))
        expect(forces and abs(fig["force_shown_in_hold_N"] - 10.0) < 1.0, f"~force during the hold: {forces[-3:]}")
        expect(s.get("hold") and "2 N" in s["hold"]["releases_when"], f"hold: {s.get('hold')}")
        fig["hold_releases_when"] = (s.get("hold") or {}).get("releases_when")
        self.robot.force = lambda k: (0.0, 0.0, 0.0)
        self.rec.wait_status("release after letting go", lambda st: st["status"] == "ok", 2.0)
        # Refused requests are warnings with the reason.
        t3 = time.monotonic()
        select = rospy.Publisher("/sharc/select_target", Int32, queue_size=1, latch=True)
        cands = rospy.Publisher("/sharc/candidates", PoseArray, queue_size=1, latch=True)
        time.sleep(0.5)
        select.publish(Int32(7))
        far = PoseArray()
        far.header.frame_id = "iiwa_link_0"
        pose = Pose()
        pose.position.x, pose.orientation.w = 1e6, 1.0
        far.poses.append(pose)
        cands.publish(far)
        time.sleep(0.5)
        expect(self.warned(t3, "select_target 7 refused"), "no warning for ~select_target 7")
        expect(self.warned(t3, "candidates refused", "beyond"), "no warning for a candidate 1e6 m away")
        expect(not [t for _, _, t in self.rec.between("logs", t3) if "targets accepted" in t or " targets" in t and
                    "refused" not in t], "a refused candidate set logged as accepted")
        # 100 mode toggles in about a second.
        t4 = time.monotonic()
        rospy.wait_for_service("/sharc/set_shared", timeout=5.0)
        toggle = rospy.ServiceProxy("/sharc/set_shared", SetBool, persistent=True)
        for i in range(100):
            toggle(i % 2 == 1)
            time.sleep(0.008)
        toggle.close()
        fig["toggle_seconds"] = round(time.monotonic() - t4, 2)
        time.sleep(1.2)
        fig["toggle_log_lines"] = len(self.rec.between("logs", t4))
        fig["log_lines_per_s"] = log_rate(self.rec.logs, t0, time.monotonic())
        expect(fig["toggle_log_lines"] <= 5, f"{fig['toggle_log_lines']} log lines for 100 toggles")
        cmds = self.rec.between("commands", t0)
        fig.update(motion(cmds))
        check_motion(fig, "tare_holds")

    def burst(self, fig):
        self.start_node("burst")
        self.until_ok()
        self.robot.stop()  # the 10 kHz robot takes over
        t0 = time.monotonic()
        before = self.rec.status()["counters"]["invalid_inputs"]
        # 0.5 s hands off first: the hand-over from this robot to the burst one leaves a gap the watchdog
        # holds for, released once the force has been low for safety.release_time.
        out = subprocess.run([self.args.burst, "10000", "3.0", "0.0", "10.0", "0.0", "0.5"], capture_output=True,
                             text=True, timeout=30)
        assert out.returncode == 0, f"burst publisher failed: {out.stderr[-500:]}"
        fig["burst"] = json.loads(out.stdout.strip().splitlines()[-1])
        time.sleep(0.2)
        t1 = time.monotonic()
        statuses = [d for _, d in self.rec.between("statuses", t0, t1)]
        min_age = min(min(d["wrench_age"], d["pose_age"]) for d in statuses)
        fig["min_age_s"] = min_age
        fig["negative_ages"] = statuses[-1].get("negative_ages")
        fig["invalid_inputs_during_burst"] = statuses[-1]["counters"]["invalid_inputs"] - before
        cmds = self.rec.between("commands", t0, t1)
        fig.update(motion(cmds))
        # The plateau of a 10 N push: (10 - deadband) / D, in the last second of the burst.
        plateau = motion([c for c in cmds if c[0] >= t1 - 1.2])["max_speed_mps"]
        fig["plateau_mps"] = plateau
        fig["log_lines_per_s"] = log_rate(self.rec.logs, t0, t1)
        expect(min_age >= 0.0, f"a negative sample age ({min_age} s)")
        expect(fig["negative_ages"] == 0, f"{fig['negative_ages']} negative ages clamped")
        expect(fig["invalid_inputs_during_burst"] == 0, f"{fig['invalid_inputs_during_burst']} spurious holds")
        expect(abs(plateau - (10.0 - DEADBAND) / DAMPING) < 0.002, f"plateau {plateau} m/s, expected 9/255")
        check_motion(fig, "burst")
        expect(fig["burst"]["rate_hz"] > 5000, f"the burst reached only {fig['burst']['rate_hz']} Hz")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True, help="the sharc_node binary")
    ap.add_argument("--burst", required=True, help="the sharc_ros_state_burst binary")
    ap.add_argument("--config", required=True)
    ap.add_argument("--overlay", required=True)
    ap.add_argument("--overlay-sensor", required=True)
    ap.add_argument("--logdir", required=True)
    ap.add_argument("--only", default="", help="comma-separated scenario names")
    args = ap.parse_args()
    rospy.init_node("sharc_hardening_test", anonymous=True, disable_signals=True)
    session = Session(args)
    names = ["start", "frames", "stamps", "nan_flood", "tare_holds", "burst"]
    if args.only:
        names = [n for n in names if n in args.only.split(",")]
    figures, failed = {}, []
    for name in names:
        fig = {}
        t = time.monotonic()
        try:
            FAILURES.clear()
            try:
                getattr(session, name)(fig)
            finally:
                if FAILURES:
                    fig["failed_checks"] = list(FAILURES)
            if FAILURES:
                raise AssertionError(" | ".join(FAILURES))
            print(f"scenario {name}: PASS ({time.monotonic() - t:.1f} s)", flush=True)
        except AssertionError as e:
            failed.append(name)
            # For the diagnosis: the node's status changes (and sample ages) in this scenario.
            t0, last, lines = None, None, []
            for t, d in session.rec.statuses:
                t0 = t if t0 is None else t0
                key = (d["status"], d.get("commanding"), d["watchdog"])
                if key != last:
                    lines.append(f"{t - t0:+.3f} s {'/'.join(map(str, key))} ages {d['wrench_age']:.4f}/{d['pose_age']:.4f}")
                    last = key
            print(f"scenario {name}: status changes:\n  " + "\n  ".join(lines[-30:]), flush=True)
            fig["failure"] = str(e)[:400]
            print(f"scenario {name}: FAIL: {e}", flush=True)
        finally:
            session.stop_node()
        figures[name] = fig
    print("figures: " + json.dumps(figures), flush=True)
    print("ros_hardening: " + ("PASS" if not failed else "FAIL: " + ", ".join(failed)), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    finally:
        rospy.signal_shutdown("done")
