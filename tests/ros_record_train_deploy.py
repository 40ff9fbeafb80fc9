#!/usr/bin/python3
"""Checks what docs/ROS.md's record-train-deploy block left in <session> (ros_record_train_deploy.sh
ran it):
  1. each recording has every protocol step, the documented columns, and one row per control cycle:
     per step rows == the loop's cycles, none dropped, the cycle numbers consecutive within and across
     steps; the node's done message counts as many cycles as rows written;
  2. the model trained on operator 1 (the recording its provenance lists) reads operator 2's session
     (never seen), streamed at its recorded rate (the t column), at least FLOOR (the figure is printed);
  3. a third session (the model on the node, operator 3): sharc_node killed (SIGKILL) in the middle of
     a step leaves the completed steps readable by `sharc evaluate` and the partial one absent.
Prints the figures as one JSON line ("figures: {...}") and exits non-zero on a failure."""

import argparse
import csv
import glob
import json
import os
import re
import signal
import subprocess
import sys
import time

import yaml

FLOOR = 0.60  # well above chance (4 classes); the figure itself is printed and documented
TRAINED = ["operator1"]  # the block's sessions, in order: recorded, then trained on
UNSEEN = "operator2"  # recorded with the trained model on the node


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def documented_columns(src):
    """The first column of docs/LEARNING.md's recording table."""
    text = open(os.path.join(src, "docs", "LEARNING.md")).read()
    start = text.index("<!-- recording-columns:begin -->")
    end = text.index("<!-- recording-columns:end -->")
    names = re.findall(r"^\| `([a-z_]+)` \|", text[start:end], re.M)
    if not names:
        fail("no recording columns documented in docs/LEARNING.md")
    return names


def check_recording(path, steps_expected, columns):
    manifest = yaml.safe_load(open(os.path.join(path, "recording.yaml")))
    if manifest.get("format") != "sharc-recording" or manifest.get("version") != 1:
        fail(f"{path}: not a version 1 recording: {manifest.get('format')} {manifest.get('version')}")
    listed = manifest["steps"]
    if steps_expected is not None and len(listed) != steps_expected:
        fail(f"{path}: {len(listed)} steps listed, the protocol has {steps_expected}")
    rows_total = 0
    previous_last = None
    for s in listed:
        if s["rows"] != s["cycles"] or s["dropped"] != 0:
            fail(f"{path} step {s['step']}: {s['rows']} rows for {s['cycles']} cycles ({s['dropped']} dropped)")
        with open(os.path.join(path, s["file"])) as f:
            magic = f.readline().strip()
            if magic != "# sharc-recording 1":
                fail(f"{path}/{s['file']}: first line '{magic}'")
            reader = csv.reader(f)
            header = next(reader)
            if header != columns:
                fail(f"{path}/{s['file']}: columns {header} are not the documented {columns}")
            cycles = [int(float(r[header.index("cycle")])) for r in reader]
        if len(cycles) != s["rows"]:
            fail(f"{path}/{s['file']}: {len(cycles)} rows, the manifest lists {s['rows']}")
        if cycles != list(range(cycles[0], cycles[0] + len(cycles))):
            fail(f"{path}/{s['file']}: cycle numbers not consecutive")
        if previous_last is not None and cycles[0] != previous_last + 1:
            fail(f"{path}/{s['file']}: starts at cycle {cycles[0]}, the previous step ended at {previous_last}")
        previous_last = cycles[-1]
        rows_total += len(cycles)
    return rows_total, len(listed)


def done_messages(block_log):
    """The JSON of each `rostopic echo -n 1 /sharc/record/done` in the block's output."""
    text = open(block_log).read()
    out = []
    for m in re.finditer(r'^data: "(.*?)"\n---', text, re.M | re.S):
        s = m.group(1).replace("\\\n  ", "").replace('\\"', '"')
        out.append(json.loads(s))
    return out


def evaluate(sharc, model, data):
    r = subprocess.run([sharc, "evaluate", "--model", model, "--data", data, "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"sharc evaluate on {data}: {r.stderr.strip()}")
    return json.loads(r.stdout)


def kill_mid_step(session, protocol, sharc):
    """Third session; SIGKILL to sharc_node while a step is being written."""
    model = os.path.join(session, "model.json")
    out = os.path.join(session, "operator3")
    log = open(os.path.join(session, "operator3.log"), "w")
    launch = subprocess.Popen(
        ["roslaunch", "sharc", "sim.launch", "plant:=ideal", "operator_start_delay:=-1", "operator_user:=3",
         f"model:={model}", f"record_protocol:={protocol}", f"record_dir:={out}"],
        stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while True:
            r = subprocess.run(["rosservice", "call", "/sharc/record/start"], capture_output=True, text=True)
            if "success: True" in r.stdout:
                break
            if time.monotonic() > deadline:
                fail("the third session's ~record/start never succeeded")
            time.sleep(1)
        # Two steps completed and the third part-written.
        deadline = time.monotonic() + 120
        while True:
            listed = []
            try:
                listed = yaml.safe_load(open(os.path.join(out, "recording.yaml")))["steps"] or []
            except (OSError, TypeError, KeyError):
                pass
            if len(listed) >= 2 and os.path.exists(os.path.join(out, "step_%03d.csv.part" % len(listed))):
                break
            if time.monotonic() > deadline:
                fail("the third session did not reach its third step")
            time.sleep(0.05)
        time.sleep(0.3)  # inside the step
        info = subprocess.run(["rosnode", "info", "/sharc"], capture_output=True, text=True).stdout
        m = re.search(r"Pid: (\d+)", info)
        if not m:
            fail("no pid of /sharc in rosnode info")
        os.kill(int(m.group(1)), signal.SIGKILL)
        time.sleep(0.5)
    finally:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
    listed = yaml.safe_load(open(os.path.join(out, "recording.yaml")))["steps"]
    files = sorted(os.path.basename(p) for p in glob.glob(os.path.join(out, "step_*.csv")))
    partial = "step_%03d.csv" % len(listed)
    if files != [s["file"] for s in listed]:
        fail(f"after the kill: step files {files}, the manifest lists {[s['file'] for s in listed]}")
    if not os.path.exists(os.path.join(out, partial + ".part")):
        fail(f"after the kill: {partial}.part (the step being written) is not there: the kill missed the step")
    readable = evaluate(sharc, model, out)  # the completed steps read as a dataset
    return {"steps_kept": len(listed), "partial_absent": partial, "rows_read": readable["samples"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--session", required=True)
    ap.add_argument("--protocol", required=True)
    ap.add_argument("--block-log", required=True)
    ap.add_argument("--sharc", required=True)
    a = ap.parse_args()
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    columns = documented_columns(src)
    steps = len(yaml.safe_load(open(a.protocol))["protocol"]["steps"])
    figures = {}
    done = done_messages(a.block_log)
    names = TRAINED + [UNSEEN]
    if [os.path.basename(d.get("dir", "")) for d in done] != names:
        fail(f"the block's done messages name {[d.get('dir') for d in done]}, expected {names} in order")
    for name, d in zip(names, done):
        rows, n = check_recording(os.path.join(a.session, name), steps, columns)
        if not (d["rows_written"] == d["cycles_recorded"] == rows and d["rows_dropped"] == 0 and d["error"] == ""):
            fail(f"{name}: done says {d}; the files hold {rows} rows")
        figures[name] = {"steps": n, "rows": rows, "cycles": d["cycles_recorded"]}
    model = os.path.join(a.session, "model.json")
    trained_on = [os.path.basename(p) for p in json.load(open(model))["provenance"]["data"]]
    if trained_on != TRAINED:
        fail(f"model.json was trained on {trained_on}, expected {TRAINED}")
    ev = evaluate(a.sharc, model, os.path.join(a.session, UNSEEN))
    figures["operator2_streamed_accuracy"] = round(ev["streamed_accuracy"], 4)
    figures["operator2_accuracy"] = round(ev["accuracy"], 4)
    figures["operator2_recall"] = ev.get("streamed_recall", ev.get("recall"))
    figures["kill"] = kill_mid_step(a.session, a.protocol, a.sharc)
    print("figures: " + json.dumps(figures))
    if ev["streamed_accuracy"] < FLOOR:
        fail(f"the deployed model reads operator 2 at {ev['streamed_accuracy']:.3f} streamed, below {FLOOR}")
    print("ok")


if __name__ == "__main__":
    main()
