#!/usr/bin/python3
"""Soak of the ROS adapters under a steady mix of faults, on a private roscore started by
tests/ros_soak.sh: sharc_sim_node (the simulated iiwa and operator) publishes its state on remapped
topics (/soak/raw/...); this file relays them to sharc_node's state topics (/iiwa/state/...) and mixes
in, at random, one fault at a time:
  drop        both streams dropped for 20-80 ms (below the watchdog) or the wrench for 150-400 ms
  delay       every message held back by 5-40 ms, for 1-3 s
  duplicate   every message sent twice, for 1-3 s
  nan         the wrench's force.x NaN for 5-50 messages
  stamp       header stamps off by up to +-10 s, for 1-20 messages
  frame       the wrench in another frame, for 0.1-1 s
  pose_stop   the pose frozen (re-sent with fresh stamps), for 0.5-3 s: a blocked arm
  services    a burst of ~set_shared toggles, ~candidates sets and ~select_target, ~tare calls
              while nobody touches the handle (off for 0.5 s before, and no grab until the node has
              taken its tare samples), and live parameter changes (dynamic_reconfigure:
              damping, refused damping <= 0, lowered speed and acceleration limits, shared), then the
              YAML's values back
The simulated operator grabs the handle for 3-8 s, heading for a new goal each time (~operator_goal: a
candidate or a point in the box), and lets go for 1-3 s (~operator_enabled), so latched holds can
release. The command topic is never touched: the checker reads the commands as the
robot does, and computes from them alone (positions and header stamps) the envelope: finite, speed,
acceleration, inside the workspace box; a jump or kink is excused only where the command lands on a
measured pose the relay sent (clamped into the box) within 0.1 s of a status in a tracking hold (the
hold restarts the command on the robot and follows it while it decelerates). At the end the faults stop, the hand
lets go and the node must come back to `ok`.

Printed as one JSON line ("soak: {...}"): violations, holds entered and released (by status), tares
accepted and grabs put off for them, RSS of sharc_node after the warm-up and at the end, command rate
and p99 jitter (header stamps), the node's latency from a wrench's relay to the first command stamped
after it (p50/p99/max; measured at this process, so it includes the transport both ways; a wrench
superseded before any cycle took it is not counted), log lines per minute. The exit status gates on violations and
unreleased holds only (--gate-figures also on RSS growth < 1 MiB, rate within 1 %, latency p99 < one
period)."""

import argparse
import bisect
import json
import math
import os
import random
import re
import threading
import time

import rospy
import yaml
from geometry_msgs.msg import Point, Pose, PoseArray, PoseStamped, WrenchStamped
from rosgraph_msgs.msg import Log
from std_msgs.msg import Int32, String
from std_srvs.srv import SetBool, Trigger

REL_TOL = 0.01     # on the speed and acceleration limits: the stamps carry the node's own dt
ABS_V = 1e-4       # [m/s]
ABS_A = 0.05       # [m/s^2]


def percentile(xs, q):
    if not xs:
        return float("nan")
    s = sorted(xs)
    return s[min(len(s) - 1, int(math.ceil(q / 100.0 * len(s))) - 1)]


def rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return -1


class Soak:
    def __init__(self, args):
        self.args = args
        self.rng = random.Random(args.seed)
        with open(args.config) as f:
            safety = yaml.safe_load(f)["safety"]
        self.v_max, self.a_max = float(safety["max_velocity"]), float(safety["max_acceleration"])
        with open(args.config) as f:
            self.damping = [float(d) for d in yaml.safe_load(f)["admittance"]["damping"]]
        self.reconf = None  # dynamic_reconfigure client of sharc_node, once it answers (run())
        self.live_changes = 0
        self.live_refusals = 0
        self.box_min, self.box_max = list(map(float, safety["workspace_min"])), list(map(float, safety["workspace_max"]))
        self.period = 1.0 / args.rate
        self.lock = threading.Lock()
        # Relay state: the fault in force and what it needs.
        self.fault = None          # (kind, until [monotonic], parameters)
        self.fault_count = {}
        self.nan_left = 0
        self.stamp_left = 0
        self.frozen_pose = None
        self.delayed = []          # (release [monotonic], publisher, message)
        self.relayed_poses = []    # (wall, (x, y, z)) of the last second
        self.wrench_wall = []      # wall times of relayed wrenches (for the latency)
        # Checker state.
        self.commands = 0
        self.stamps = []           # command header stamps [s]
        self.arrivals = []         # command arrival, wall [s]
        self.prev = None           # (stamp, position, velocity or None)
        self.jump_excused = 0
        self.violations = {"nonfinite": 0, "velocity": 0, "acceleration": 0, "workspace": 0}
        self.first_violation = None
        self.status = None
        self.last_status = {}
        self.raw_wrench_time, self.raw_pose_time = 0.0, 0.0  # monotonic arrival of the simulator's newest
        self.status_time = 0.0
        self.tracking_stamps = []  # stamps of statuses in a tracking hold
        self.restarts = []         # stamps of the jumps excused as a tracking hold's restart
        self.holds_entered, self.holds_released = 0, 0
        self.hold_causes = {}
        self.in_hold = False
        self.log_lines = 0
        self.log_samples = []
        self.measuring = False
        self.latencies = []
        self.last_used_wrench = None
        self.largest_excused_m = 0.0
        self.service_errors = 0
        # The hand and the tare share hand_lock: a tare starts only with the hand off for 0.5 s, and the
        # hand grabs again only once the node has finished taring (tares_in_progress: service bursts run in
        # threads of their own and may overlap), see services().
        self.hand_lock = threading.Lock()
        self.hand_on, self.hand_off_since = False, time.monotonic()
        self.tares_in_progress = 0
        self.tares, self.grabs_deferred = 0, 0  # accepted ~tare calls; grabs put off until a tare was done
        self.path_m, self.moving_s = 0.0, 0.0  # how far and how long the command moved (above 1 cm/s)

        self.pose_pub = rospy.Publisher("/iiwa/state/CartesianPose", PoseStamped, queue_size=50, tcp_nodelay=True)
        self.wrench_pub = rospy.Publisher("/iiwa/state/CartesianWrench", WrenchStamped, queue_size=50,
                                          tcp_nodelay=True)
        self.candidates_pub = rospy.Publisher("/sharc/candidates", PoseArray, queue_size=5)
        self.select_pub = rospy.Publisher("/sharc/select_target", Int32, queue_size=5)
        self.goal_pub = rospy.Publisher("/sharc_sim/operator_goal", Point, queue_size=1, latch=True)
        rospy.Subscriber("/soak/raw/pose", PoseStamped, self.on_pose, queue_size=50, tcp_nodelay=True)
        rospy.Subscriber("/soak/raw/wrench", WrenchStamped, self.on_wrench, queue_size=50, tcp_nodelay=True)
        rospy.Subscriber("/iiwa/command/CartesianPose", PoseStamped, self.on_command, queue_size=10000,
                         tcp_nodelay=True)
        rospy.Subscriber("/sharc/status", String, self.on_status, queue_size=1000)
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=10000)
        threading.Thread(target=self.release_delayed, daemon=True).start()

    # ---- the relay ----------------------------------------------------------------------------------
    def active(self, now):
        f = self.fault
        return f[0] if f is not None and now < f[1] else None

    def send(self, pub, msg, now):
        kind = self.active(now)
        if kind == "delay":
            with self.lock:
                self.delayed.append((now + self.fault[2], pub, msg))
            return
        self.publish(pub, msg)
        if kind == "duplicate":
            self.publish(pub, msg)

    def publish(self, pub, msg):
        if pub is self.wrench_pub:
            w = time.time()
            with self.lock:
                self.wrench_wall.append(w)
        try:
            pub.publish(msg)
        except rospy.ROSException:
            pass  # shutting down

    def release_delayed(self):
        while not rospy.is_shutdown():
            now = time.monotonic()
            with self.lock:
                due = [d for d in self.delayed if d[0] <= now]
                self.delayed = [d for d in self.delayed if d[0] > now]
            for _, pub, msg in due:
                self.publish(pub, msg)
            time.sleep(0.001)

    def on_pose(self, m):
        now = time.monotonic()
        self.raw_pose_time = now
        kind = self.active(now)
        if kind == "drop_both":
            return
        if kind == "pose_stop":
            if self.frozen_pose is None:
                self.frozen_pose = m.pose
            m.pose = self.frozen_pose
        else:
            self.frozen_pose = None
        if self.stamp_left > 0:
            m.header.stamp = rospy.Time.from_sec(max(0.0, m.header.stamp.to_sec() + self.rng.uniform(-10.0, 10.0)))
        p = m.pose.position
        w = time.time()
        with self.lock:
            self.relayed_poses.append((w, (p.x, p.y, p.z)))
            while self.relayed_poses and self.relayed_poses[0][0] < w - 1.0:
                self.relayed_poses.pop(0)
        self.send(self.pose_pub, m, now)

    def on_wrench(self, m):
        now = time.monotonic()
        self.raw_wrench_time = now
        kind = self.active(now)
        if kind in ("drop_both", "drop_wrench"):
            return
        if kind == "frame":
            m.header.frame_id = "soak_other_frame"
        if self.nan_left > 0:
            self.nan_left -= 1
            m.wrench.force.x = float("nan")
        if self.stamp_left > 0:
            self.stamp_left -= 1
            m.header.stamp = rospy.Time.from_sec(max(0.0, m.header.stamp.to_sec() + self.rng.uniform(-10.0, 10.0)))
        self.send(self.wrench_pub, m, now)

    # ---- the checker --------------------------------------------------------------------------------
    def violation(self, what, detail):
        self.violations[what] += 1
        if self.first_violation is None:
            self.first_violation = f"{what}: {detail}"
        if sum(self.violations.values()) <= 20:
            print(f"soak: violation {what}: {detail}", flush=True)

    def restart_on_robot(self, stamp, p):
        """A tracking hold may restart the command on a measured pose the relay sent, clamped into the box
        (that a tracking hold was on is checked at the end: its status may arrive after the command)."""
        with self.lock:
            poses = list(self.relayed_poses)
        for w, q in poses:
            if w < stamp - 0.2:  # the node's newest pose at the cycle, or one held back by a delay fault
                continue
            c = [min(max(q[i], self.box_min[i]), self.box_max[i]) for i in range(3)]
            if math.dist(c, p) <= 0.02 + self.v_max * 2 * self.period:  # the stopping margin, a step on
                return True
        return False

    def on_command(self, m):
        arrival = time.time()
        stamp = m.header.stamp.to_sec()
        p = (m.pose.position.x, m.pose.position.y, m.pose.position.z)
        q = m.pose.orientation
        with self.lock:
            self.commands += 1
            if self.measuring:
                self.stamps.append(stamp)
                self.arrivals.append(arrival)
                # The newest wrench relayed before this cycle's stamp: the one the cycle took (counted at
                # the first cycle that took it; later ones reuse it while no newer one comes, e.g. in a drop).
                i = bisect.bisect_right(self.wrench_wall, stamp) - 1
                if i >= 0 and self.wrench_wall[i] != self.last_used_wrench:
                    self.last_used_wrench = self.wrench_wall[i]
                    self.latencies.append(arrival - self.wrench_wall[i])
                if len(self.wrench_wall) > 4000:
                    del self.wrench_wall[:2000]
        if not all(math.isfinite(x) for x in p + (q.x, q.y, q.z, q.w)):
            self.violation("nonfinite", f"command {p}")
            self.prev = None
            return
        if any(p[i] < self.box_min[i] - 1e-9 or p[i] > self.box_max[i] + 1e-9 for i in range(3)):
            self.violation("workspace", f"command {p} outside the box")
        if self.prev is not None:
            t0, p0, v0 = self.prev
            dt = stamp - t0
            if dt <= 0.0:
                return  # a duplicate delivery: nothing new
            v = [(p[i] - p0[i]) / dt for i in range(3)]
            speed = math.sqrt(sum(x * x for x in v))
            if self.measuring:
                self.path_m += speed * dt
                self.moving_s += dt if speed > 0.01 else 0.0
            acc = (math.sqrt(sum((v[i] - v0[i]) ** 2 for i in range(3))) / dt) if v0 is not None else 0.0
            fast = speed > self.v_max * (1 + REL_TOL) + ABS_V
            sharp = acc > self.a_max * (1 + REL_TOL) + ABS_A
            what = (f"|v| {speed:.4f} m/s, |a| {acc:.3f} m/s^2 at {stamp:.3f} (dt {dt * 1e3:.2f} ms, "
                    f"from {tuple(round(x, 5) for x in p0)} to {tuple(round(x, 5) for x in p)})")
            if (fast or sharp) and self.restart_on_robot(stamp, p):
                # In a tracking hold the command follows the robot (a restart, or the measured pose while the
                # hold decelerates): where the robot is, not a motion asked of it. Checked at the end against
                # the statuses; the velocity state from here on is the controller's, not the jump's.
                self.jump_excused += 1
                self.largest_excused_m = max(self.largest_excused_m, speed * dt)
                self.restarts.append((stamp, "velocity" if fast else "acceleration", what))
                self.prev = (stamp, p, None)
                return
            if fast:
                self.violation("velocity", what)
            elif sharp:
                self.violation("acceleration", what)
            self.prev = (stamp, p, v)
        else:
            self.prev = (stamp, p, None)

    def on_status(self, m):
        d = json.loads(m.data)
        s = d.get("status")
        hold = d.get("hold") or {}
        if hold.get("latch") == "tracking_error" or s == "tracking_error":
            with self.lock:
                self.tracking_stamps.append(d.get("stamp", time.time()))
        with self.lock:
            self.status, self.status_time, self.last_status = s, time.monotonic(), d
            if not d.get("commanding"):
                return
            if s != "ok" and not self.in_hold:
                self.in_hold = True
                self.holds_entered += 1
                self.hold_causes[s] = self.hold_causes.get(s, 0) + 1
            elif s == "ok" and self.in_hold:
                self.in_hold = False
                self.holds_released += 1

    def on_log(self, m):
        if m.name == "/sharc" and self.measuring:
            with self.lock:
                self.log_lines += 1

    # ---- the fault schedule and the operator ----------------------------------------------------------
    def services(self):
        shared = rospy.ServiceProxy("/sharc/set_shared", SetBool)
        tare = rospy.ServiceProxy("/sharc/tare", Trigger)
        try:
            for _ in range(self.rng.randint(2, 10)):
                shared(self.rng.random() < 0.5)
            shared(True)
            # Taring takes whatever the sensor reads as its zero: only with nobody touching the handle
            # (docs/SAFETY.md), from before the call until the node has taken its last tare sample. A hand
            # that grabs inside the tare window is averaged into the zero, and the hold after it can never
            # release once the hand is off (the force then reads as the push's opposite, and a re-tare is
            # refused). So the hand must have been off for 0.5 s (the relay's delays and the arm's
            # settling), and the operator does not grab again until the node has left `taring`.
            with self.hand_lock:
                quiet = not self.hand_on and time.monotonic() - self.hand_off_since > 0.5
                self.tares_in_progress += int(quiet)
            if quiet:
                try:
                    window_s = 0.0
                    for _ in range(self.rng.randint(1, 3)):
                        r = tare()  # each accepted call starts the tare window again
                        n = re.search(r"over the next (\d+) samples", r.message) if r.success else None
                        if n:
                            window_s = int(n.group(1)) / self.args.rate
                            self.tares += 1
                    # The window is tare_samples accepted wrench samples from the cycle that took the request
                    # (the reply says how many), longer when the relay drops or refuses some (a stale or
                    # invalid sample is not taken): three times its nominal length, and until the status
                    # (a stale hold outranks it) no longer says `taring`.
                    t_tared = time.monotonic()
                    if window_s > 0.0:
                        self.wait_for(lambda: time.monotonic() - t_tared >= 3.0 * window_s and
                                      self.status != "taring", 10.0)
                finally:
                    with self.hand_lock:
                        self.tares_in_progress -= 1
        except rospy.ServiceException:
            self.service_errors += 1
        self.live_burst()
        for _ in range(self.rng.randint(1, 5)):
            msg = PoseArray()
            msg.header.frame_id = "iiwa_link_0"
            msg.header.stamp = rospy.Time.now()
            for _ in range(self.rng.randint(0, 6)):
                pose = Pose()
                pose.position.x = self.rng.uniform(self.box_min[0], self.box_max[0])
                pose.position.y = self.rng.uniform(self.box_min[1], self.box_max[1])
                pose.position.z = self.rng.uniform(self.box_min[2], self.box_max[2])
                pose.orientation.w = 1.0
                msg.poses.append(pose)
            self.candidates_pub.publish(msg)
            self.select_pub.publish(Int32(self.rng.randint(-1, 6)))
            time.sleep(0.05)
        self.restore_candidates()

    def live_burst(self):
        # Live parameter changes through dynamic_reconfigure, valid and refused (D <= 0), limits lowered
        # only (the checker holds the commands to the YAML's), then the YAML's values back.
        if self.reconf is None:
            return
        axes = ("damping_x", "damping_y", "damping_z")
        try:
            for _ in range(self.rng.randint(1, 3)):
                kind = self.rng.randrange(5)
                if kind == 0:
                    change = {self.rng.choice(axes): self.rng.uniform(100.0, 400.0)}
                elif kind == 1:
                    change = {self.rng.choice(axes): self.rng.choice([0.0, -5.0])}
                    self.live_refusals += 1
                elif kind == 2:
                    change = {"max_velocity": self.rng.uniform(0.3, 1.0) * self.v_max}
                elif kind == 3:
                    change = {"max_acceleration": self.rng.uniform(0.3, 1.0) * self.a_max}
                else:
                    change = {"shared": self.rng.random() < 0.5}
                self.reconf.update_configuration(change)
                self.live_changes += 1
            restore = dict(zip(axes, self.damping))
            restore.update(max_velocity=self.v_max, max_acceleration=self.a_max, shared=True)
            self.reconf.update_configuration(restore)
        except Exception:  # dynamic_reconfigure raises its own and rospy's errors on a slow reply
            self.service_errors += 1

    def restore_candidates(self):
        msg = PoseArray()
        msg.header.frame_id = "iiwa_link_0"
        msg.header.stamp = rospy.Time.now()
        for c in self.args.candidates:
            pose = Pose()
            pose.position.x, pose.position.y, pose.position.z = c
            pose.orientation.w = 1.0
            msg.poses.append(pose)
        self.candidates_pub.publish(msg)

    def next_fault(self):
        kinds = ["drop_short", "drop_long", "delay", "duplicate", "nan", "stamp", "frame", "pose_stop", "services"]
        kind = self.rng.choice(kinds)
        self.fault_count[kind] = self.fault_count.get(kind, 0) + 1
        now = time.monotonic()
        if kind == "drop_short":
            self.fault = ("drop_both", now + self.rng.uniform(0.02, 0.08), None)
        elif kind == "drop_long":
            self.fault = ("drop_wrench", now + self.rng.uniform(0.15, 0.4), None)
        elif kind == "delay":
            self.fault = ("delay", now + self.rng.uniform(1.0, 3.0), self.rng.uniform(0.005, 0.04))
        elif kind == "duplicate":
            self.fault = ("duplicate", now + self.rng.uniform(1.0, 3.0), None)
        elif kind == "nan":
            self.nan_left = self.rng.randint(5, 50)
        elif kind == "stamp":
            self.stamp_left = self.rng.randint(1, 20)
        elif kind == "frame":
            self.fault = ("frame", now + self.rng.uniform(0.1, 1.0), None)
        elif kind == "pose_stop":
            self.fault = ("pose_stop", now + self.rng.uniform(0.5, 3.0), None)
        else:
            threading.Thread(target=self.services, daemon=True).start()

    def operator(self, on):
        try:
            rospy.ServiceProxy("/sharc_sim/operator_enabled", SetBool)(on)
        except rospy.ServiceException:
            pass

    def wait_for(self, predicate, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if predicate():
                return True
            time.sleep(0.05)
        return False

    def run(self):
        a = self.args
        rospy.wait_for_service("/sharc/set_shared", timeout=60)
        rospy.wait_for_service("/sharc_sim/operator_enabled", timeout=60)
        if not self.wait_for(lambda: self.status == "ok", 60):
            raise SystemExit(f"soak: sharc_node did not reach ok (status {self.status})")
        try:
            import dynamic_reconfigure.client
            self.reconf = dynamic_reconfigure.client.Client("/sharc", timeout=30)
        except Exception as e:  # a node built without it: the soak goes on without live changes
            print(f"soak: no dynamic_reconfigure on /sharc ({e}); no live changes", flush=True)
        t_start = time.monotonic()
        t_end = t_start + a.duration
        t_fault = t_start + a.warmup * 0.5
        hand_on, t_hand, grab_waiting = False, t_start + 1.0, False
        rss_warm, warm_done = None, False
        self.measuring = True
        t_measure = time.monotonic()
        while time.monotonic() < t_end and not rospy.is_shutdown():
            now = time.monotonic()
            if now >= t_hand and not hand_on and self.tares_in_progress:  # no grab while the node tares
                if not grab_waiting:
                    grab_waiting = True
                    self.grabs_deferred += 1
            elif now >= t_hand:
                grab_waiting = False
                hand_on = not hand_on
                if hand_on:  # heads somewhere new: a candidate, or anywhere in the inner half of the box
                    g = (self.rng.choice(a.candidates) if self.rng.random() < 0.5 else
                         [self.rng.uniform(0.75 * lo + 0.25 * hi, 0.25 * lo + 0.75 * hi)
                          for lo, hi in zip(self.box_min, self.box_max)])
                    self.goal_pub.publish(Point(*g))
                    time.sleep(0.05)
                with self.hand_lock:
                    if hand_on and self.tares_in_progress:  # a tare began meanwhile: grab once it is done
                        hand_on, grab_waiting = False, True
                        self.grabs_deferred += 1
                    else:
                        # Marked on before the simulator is told, off only once it has been: a tare never
                        # sees the hand off while it is on.
                        if hand_on:
                            self.hand_on = True
                        self.operator(hand_on)
                        if not hand_on:
                            self.hand_on, self.hand_off_since = False, time.monotonic()
                        t_hand = time.monotonic() + (self.rng.uniform(3.0, 8.0) if hand_on else
                                                     self.rng.uniform(1.0, 3.0))
            if now >= t_fault:
                self.next_fault()
                t_fault = now + self.rng.uniform(1.0, 4.0)
            if not warm_done and now - t_start >= a.warmup:
                rss_warm, warm_done = rss_kib(a.node_pid), True
            time.sleep(0.01)
        measured_s = time.monotonic() - t_measure
        self.measuring = False
        rss_end = rss_kib(a.node_pid)
        # The end: no more faults, the hand lets go; every hold must release.
        self.fault, self.nan_left, self.stamp_left = None, 0, 0
        self.operator(False)
        self.hand_on = False
        self.restore_candidates()
        released = self.wait_for(lambda: self.status == "ok" and not self.in_hold, 10.0)
        time.sleep(0.5)
        # Following the robot is excused only within 0.1 s of a status in a tracking hold (statuses come at
        # 20 Hz and at once on every change).
        for t, kind, what in self.restarts:
            i = bisect.bisect_left(self.tracking_stamps, t - 0.1)
            if i >= len(self.tracking_stamps) or self.tracking_stamps[i] > t + 0.1:
                self.violation(kind, what + " onto a relayed pose, without a tracking hold")
        with self.lock:
            stamps, arrivals, lat = list(self.stamps), list(self.arrivals), list(self.latencies)
        gaps = [b - a_ for a_, b in zip(stamps, stamps[1:]) if b > a_]
        jitter = [abs(g - self.period) for g in gaps]
        arrival_gaps = [b - a_ for a_, b in zip(arrivals, arrivals[1:])]
        report = {
            "duration_s": round(measured_s, 1),
            "seed": a.seed,
            "violations": self.violations,
            "first_violation": self.first_violation,
            "tracking_follow_excused": self.jump_excused,
            "largest_excused_step_m": round(self.largest_excused_m, 4),
            "command_path_m": round(self.path_m, 2),
            "command_moving_s": round(self.moving_s, 1),
            "holds_entered": self.holds_entered,
            "holds_released": self.holds_released,
            "holds_by_status": self.hold_causes,
            "all_released_at_end": bool(released and self.holds_entered == self.holds_released),
            "faults_injected": self.fault_count,
            "service_errors": self.service_errors,
            "tares": self.tares,
            "grabs_deferred_for_tare": self.grabs_deferred,
            "live_changes": self.live_changes,
            "live_refusals_asked": self.live_refusals,
            "rss_kib_after_warmup": rss_warm,
            "rss_kib_end": rss_end,
            "rss_growth_kib": (rss_end - rss_warm) if rss_warm and rss_warm > 0 and rss_end > 0 else None,
            "warmup_s": a.warmup,
            "commands": len(stamps),
            "command_rate_hz": round((len(stamps) - 1) / (stamps[-1] - stamps[0]), 3) if len(stamps) > 1 else 0,
            "command_rate_nominal_hz": a.rate,
            "jitter_p99_ms": round(percentile(jitter, 99) * 1e3, 3),
            "jitter_max_ms": round(max(jitter) * 1e3, 3) if jitter else None,
            "arrival_gap_p99_ms": round(percentile(arrival_gaps, 99) * 1e3, 3),
            "latency_ms": {"p50": round(percentile(lat, 50) * 1e3, 3), "p99": round(percentile(lat, 99) * 1e3, 3),
                           "max": round(max(lat) * 1e3, 3) if lat else None, "samples": len(lat)},
            "log_lines_per_min": round(self.log_lines / (measured_s / 60.0), 1),
        }
        print("soak: " + json.dumps(report), flush=True)
        ok = sum(self.violations.values()) == 0 and report["all_released_at_end"]
        if a.gate_figures:
            ok = ok and report["rss_growth_kib"] is not None and report["rss_growth_kib"] < 1024
            ok = ok and abs(report["command_rate_hz"] - a.rate) <= 0.01 * a.rate
            ok = ok and report["latency_ms"]["p99"] < self.period * 1e3
        if not released:
            now = time.monotonic()
            d = self.last_status
            print("soak: not released; the simulator's last wrench %.3f s ago, last pose %.3f s ago; last status: %s"
                  % (now - self.raw_wrench_time, now - self.raw_pose_time,
                     json.dumps({k: d.get(k) for k in ("status", "hold", "watchdog", "wrench_age", "pose_age", "input",
                                                        "force_measured", "latch", "release_elapsed")})), flush=True)
        if not ok:
            print("soak: FAILED" + (f" (first violation: {self.first_violation})" if self.first_violation else
                                    f" (holds entered {self.holds_entered}, released {self.holds_released}, "
                                    f"final status {self.status})"), flush=True)
        return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=60.0, help="seconds under faults")
    ap.add_argument("--warmup", type=float, default=15.0, help="seconds before the RSS reference")
    ap.add_argument("--config", required=True, help="the YAML document both nodes run (its safety section)")
    ap.add_argument("--rate", type=float, default=100.0, help="ros.rate of the node [Hz]")
    ap.add_argument("--node-pid", type=int, required=True)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--gate-figures", action="store_true")
    args = ap.parse_args()
    with open(args.config) as f:
        args.candidates = [tuple(map(float, c)) for c in yaml.safe_load(f)["targets"]["candidates"]]
    rospy.init_node("sharc_soak", anonymous=True, disable_signals=True)
    raise SystemExit(Soak(args).run())


if __name__ == "__main__":
    main()
