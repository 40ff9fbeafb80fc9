#!/usr/bin/python3
"""Checks a running sim.launch session (started by ros_integration.sh):
  1. sharc_node commands at the configured rate (within 10 %), measured over a window on the header
     stamps and on the arrival times;
  2. in shared mode, the simulated operator's push toward candidate `target` makes the controller
     select it, and the robot (the plant's measured pose) reaches it;
  3. pausing the sim's wrench stream trips the watchdog within its timeout (plus one cycle and the
     transport), after which the commanded pose holds still; letting go and resuming recovers;
  4. after the recovery the operator pushes again and the robot reaches the target.
  5. the run-time interfaces: ~set_shared switches to passive and back, ~candidates replaces the
     candidate targets.
Prints the measured figures as one JSON line ("figures: {...}") and exits non-zero on a failure."""

import argparse
import json
import math
import sys
import threading
import time

import rospy
from geometry_msgs.msg import Pose, PoseArray, PoseStamped
from std_msgs.msg import String
from std_srvs.srv import SetBool


class Session:
    def __init__(self):
        self.lock = threading.Lock()
        self.status = None          # newest sharc status (dict)
        self.status_log = []        # (monotonic arrival, dict)
        self.sim = None             # newest sim status
        self.commands = []          # (monotonic arrival, header stamp [s], position)
        rospy.Subscriber("/sharc/status", String, self.on_status, queue_size=100)
        rospy.Subscriber("/sharc_sim/status", String, self.on_sim, queue_size=10)
        rospy.Subscriber("/iiwa/command/CartesianPose", PoseStamped, self.on_command, queue_size=1000,
                         tcp_nodelay=True)

    def on_status(self, msg):
        d = json.loads(msg.data)
        with self.lock:
            self.status = d
            self.status_log.append((time.monotonic(), d))

    def on_sim(self, msg):
        with self.lock:
            self.sim = json.loads(msg.data)

    def on_command(self, msg):
        p = msg.pose.position
        with self.lock:
            self.commands.append((time.monotonic(), msg.header.stamp.to_sec(), (p.x, p.y, p.z)))

    def wait_for(self, what, predicate, timeout):
        """Waits until predicate(status, sim) holds; returns the monotonic time it first did."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self.lock:
                if self.status is not None and self.sim is not None and predicate(self.status, self.sim):
                    return time.monotonic()
            time.sleep(0.005)
        with self.lock:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}; "
                                 f"last status: {json.dumps(self.status)}; last sim: {json.dumps(self.sim)}")

    def commands_between(self, t0, t1):
        with self.lock:
            return [c for c in self.commands if t0 <= c[0] <= t1]


def service(name, value):
    rospy.wait_for_service(name, timeout=10.0)
    reply = rospy.ServiceProxy(name, SetBool)(value)
    assert reply.success, f"{name}({value}) failed: {reply.message}"


def rates(cmds):
    n = len(cmds)
    assert n > 10, f"only {n} commands"
    by_stamp = (n - 1) / (cmds[-1][1] - cmds[0][1])
    by_arrival = (n - 1) / (cmds[-1][0] - cmds[0][0])
    return by_stamp, by_arrival


def reach(s, target, figures, key, timeout):
    """Operator on, wait for the selection of `target` and the robot's arrival there."""
    t_on = time.monotonic()
    service("/sharc_sim/operator_enabled", True)
    t_sel = s.wait_for(f"selection of target {target}",
                       lambda st, sim: st["selected_target"] == target and st["shared"], timeout)
    with s.lock:
        assert s.status["mode"] in ("active", "guiding"), f"selected but mode {s.status['mode']}"
    t_reach = s.wait_for(f"robot at target {target}", lambda st, sim: sim["distance_to_goal"] < 0.03, timeout)
    figures[key + "_select_s"] = round(t_sel - t_on, 3)
    figures[key + "_reach_s"] = round(t_reach - t_on, 3)
    return t_sel


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--target", type=int, default=1)
    ap.add_argument("--rate", type=float, default=100.0)
    ap.add_argument("--watchdog", type=float, default=0.1)
    ap.add_argument("--plant", default="ideal")
    args = ap.parse_args()
    rospy.init_node("sharc_integration_test", anonymous=True, disable_signals=True)
    s = Session()
    figures = {"plant": args.plant, "configured_rate_hz": args.rate, "watchdog_timeout_s": args.watchdog}

    # Start-up: taring, then the release check; the hand is off the handle meanwhile.
    s.wait_for("sharc_node ok and commanding", lambda st, sim: st["status"] == "ok" and st["commanding"], 40.0)
    with s.lock:
        assert s.status["shared"], "shared mode expected at start (shared.enabled: true)"

    # 1. Command rate over a 3 s window.
    t0 = time.monotonic()
    time.sleep(3.0)
    by_stamp, by_arrival = rates(s.commands_between(t0, time.monotonic()))
    figures["rate_by_stamp_hz"] = round(by_stamp, 2)
    figures["rate_by_arrival_hz"] = round(by_arrival, 2)
    for r in (by_stamp, by_arrival):
        assert abs(r - args.rate) <= 0.1 * args.rate, f"command rate {r:.1f} Hz, configured {args.rate} Hz"

    # 2. Shared mode: push toward the target until it is selected; let the robot move, then ...
    t_on = time.monotonic()
    service("/sharc_sim/operator_enabled", True)
    t_sel = s.wait_for(f"selection of target {args.target}",
                       lambda st, sim: st["selected_target"] == args.target, 30.0)
    figures["first_select_s"] = round(t_sel - t_on, 3)
    time.sleep(0.3)
    with s.lock:
        moving_mode = s.status["mode"]
        d_before = s.sim["distance_to_goal"]

    # 3. ... stop the wrench stream mid-motion: the watchdog must trip within its timeout.
    t_pause = time.monotonic()
    service("/sharc_sim/pause_wrench", True)
    t_trip = s.wait_for("the watchdog", lambda st, sim: st["watchdog"] and st["status"] == "stale_sensor",
                        5.0)
    latency = t_trip - t_pause
    figures["watchdog_latency_s"] = round(latency, 3)
    with s.lock:
        figures["wrench_age_at_trip_s"] = round(s.status["wrench_age"], 3)
        assert s.status["mode"] == "hold", f"mode {s.status['mode']} under the watchdog"
    # Bound: the timeout, one control cycle, the status hand-off and the transport (one machine).
    assert latency <= args.watchdog + 2.0 / args.rate + 0.05, f"watchdog tripped after {latency:.3f} s"
    # Holding: after a short deceleration the commanded pose stays put.
    time.sleep(0.6)
    held = s.commands_between(t_trip + 0.3, time.monotonic())
    assert len(held) > 10, "commands stopped altogether under the watchdog (expected: hold pose)"
    spread = max(math.dist(held[0][2], c[2]) for c in held)
    figures["hold_drift_m"] = round(spread, 5)
    figures["moving_mode_before_pause"] = moving_mode
    assert spread < 0.002, f"command moved {spread * 1000:.1f} mm while holding"
    with s.lock:
        d_hold = s.sim["distance_to_goal"]
    assert d_hold > 0.03, "the robot reached the target before the pause; nothing was stopped"
    figures["distance_left_at_hold_m"] = round(d_hold, 3)
    figures["distance_at_pause_m"] = round(d_before, 3)

    # Recovery: the operator lets go, the stream resumes, the hold is released.
    service("/sharc_sim/operator_enabled", False)
    service("/sharc_sim/pause_wrench", False)
    t_resume = time.monotonic()
    t_ok = s.wait_for("recovery after the watchdog", lambda st, sim: st["status"] == "ok" and not st["watchdog"],
                      10.0)
    figures["recovery_s"] = round(t_ok - t_resume, 3)

    # 4. Push again: the robot reaches the target the operator heads for.
    reach(s, args.target, figures, "second", 40.0)
    s.wait_for(f"reached_target == {args.target}", lambda st, sim: st["reached_target"] == args.target, 10.0)
    with s.lock:
        figures["final_distance_m"] = round(s.sim["distance_to_goal"], 4)
        figures["targets_selected"] = s.status["counters"]["targets_selected"]
        figures["missed_deadlines"] = s.status["loop"]["missed_deadlines"]
        figures["max_lateness_us"] = s.status["loop"]["max_lateness_us"]
        # Transitions of (status, mode, behaviour, selected target), for the log.
        seen, last = [], None
        for t, d in s.status_log:
            key = (d["status"], d["mode"], d["behaviour"], d["selected_target"])
            if key != last:
                seen.append(f"{t - t0:+.2f} {'/'.join(map(str, key))}")
                last = key
    print("transitions:\n  " + "\n  ".join(seen), flush=True)

    # 5. Passive mode and back, over the service; new candidates over the topic.
    service("/sharc/set_shared", False)
    s.wait_for("passive mode", lambda st, sim: not st["shared"] and st["mode"] == "passive", 5.0)
    service("/sharc/set_shared", True)
    s.wait_for("shared mode again", lambda st, sim: st["shared"] and st["mode"] != "passive", 5.0)
    pub = rospy.Publisher("/sharc/candidates", PoseArray, queue_size=1, latch=True)
    msg = PoseArray()
    msg.header.frame_id = "iiwa_link_0"
    for xyz in ((0.45, 0.1, 0.35), (0.45, -0.1, 0.35)):
        p = Pose()
        p.position.x, p.position.y, p.position.z = xyz
        p.orientation.w = 1.0
        msg.poses.append(p)
    pub.publish(msg)
    s.wait_for("two new candidates", lambda st, sim: len(st["candidates"]) == 2 and
               abs(st["candidates"][1]["position"][1] + 0.1) < 1e-9, 5.0)

    # The rate over the whole session, too.
    by_stamp, by_arrival = rates(s.commands_between(t0, time.monotonic()))
    figures["session_rate_by_stamp_hz"] = round(by_stamp, 2)
    figures["session_rate_by_arrival_hz"] = round(by_arrival, 2)
    assert abs(by_stamp - args.rate) <= 0.1 * args.rate, f"session command rate {by_stamp:.1f} Hz"
    print("figures: " + json.dumps(figures), flush=True)
    print("ros_integration: PASS", flush=True)


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print(f"ros_integration: FAIL: {e}", flush=True)
        sys.exit(1)
    finally:
        rospy.signal_shutdown("done")
