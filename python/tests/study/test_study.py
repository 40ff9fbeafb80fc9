"""sharc.study on real dask clusters: a scheduler and two workers on the loopback interface connected by
address, the default LocalCluster, a worker killed mid-sweep, Ctrl-C and resume, and an Optuna study
interrupted and resumed from its SQLite file. The tables must equal a serial run bit for bit.

Run by ctest as `python_study` (or: PYTHONPATH=build/python /usr/bin/python3 -m pytest python/tests/study).
The ideal plant and one trial per user keep it short; the MuJoCo plant runs the same code."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

sharc = pytest.importorskip("sharc", reason="the sharc package is not built or not on PYTHONPATH (build/python)")
pytest.importorskip("distributed", reason="dask.distributed is not installed (Debian: python3-distributed)")
st = pytest.importorskip("sharc.study")

GRID = st.grid({"shared.yield_onset": [6.0, 12.0], "motion.omega": [1.5, 2.5]})
RUN = dict(users=4, trials=1, plant="ideal", progress=False)


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in [os.path.dirname(os.path.dirname(sharc.__file__)),
                                                    env.get("PYTHONPATH", "")] if p)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _finished(directory):
    """Tasks in a journal (not the temporary files of one being written)."""
    directory = str(directory)
    if not os.path.isdir(directory):
        return 0
    return sum(1 for f in os.listdir(directory) if f.endswith(".json") and not f.startswith("."))


def _wait(predicate, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


@pytest.fixture(scope="module")
def serial_table():
    return st.sweep(GRID, client="serial", **RUN)


@pytest.fixture()
def loopback(tmp_path):
    # `dask scheduler` and two `dask worker` processes connected by address, as on other machines.
    cluster = st.ProcessCluster(2, str(tmp_path / "cluster"))
    try:
        assert cluster.address.startswith("tcp://127.0.0.1:")
        client = cluster.client()
        try:
            yield cluster, client
        finally:
            client.close()
    finally:
        cluster.close()


def test_serial_run_is_the_users_own_runs(serial_table):
    # Every row is the user's own trial: shared from the configuration's run, passive from the shared
    # passive task (the grid's keys do not reach the passive mode), both equal to a direct run.
    base = st._load_base(None)
    for ci, overrides in enumerate(GRID):
        doc = st.apply_overrides(base, overrides)
        whole = sharc.sim.case_study(doc, users=4, trials=1, plant="ideal", threads=1)
        for mode in ("shared", "passive"):
            rows = serial_table.select(config=ci, mode=mode)
            assert [r["user"] for r in rows] == [0, 1, 2, 3]
            assert [r["force_mean"] for r in rows] == whole[mode]["user_force_mean"]
            assert sum(r["fight_time"] for r in rows) == pytest.approx(whole[mode]["fight_time"], abs=1e-9)
            assert sum(r["tasks_completed"] for r in rows) == whole[mode]["tasks_completed"]
    # The grid moves the shared mode and only it.
    assert len({r["force_mean"] for r in serial_table.select(mode="shared", user=0)}) == 4
    assert len({r["force_mean"] for r in serial_table.select(mode="passive", user=0)}) == 1


def test_loopback_cluster_equals_serial_bit_for_bit(serial_table, loopback, tmp_path):
    cluster, client = loopback
    table = st.sweep(GRID, client=client, block=3, out=str(tmp_path / "out"), **RUN)
    assert table.to_csv() == serial_table.to_csv()
    with open(tmp_path / "out" / "results.csv") as f:
        assert f.read() == serial_table.to_csv()
    # 4 configurations x 2 blocks, and the 2 passive blocks they share.
    assert _finished(tmp_path / "out" / "tasks") == 10


def test_default_local_cluster_equals_serial(serial_table):
    assert st.sweep(GRID, block=1, **RUN).to_csv() == serial_table.to_csv()


def test_killed_worker_still_gives_the_same_table(serial_table, loopback, tmp_path):
    cluster, client = loopback
    out = tmp_path / "kill"
    result = {}

    def run():
        try:
            result["table"] = st.sweep(GRID, client=client, block=1, out=str(out), **RUN)
        except BaseException as e:  # noqa: BLE001  (reported below)
            result["error"] = e

    thread = threading.Thread(target=run)
    thread.start()
    # Kill one worker once a few of the 20 tasks are done and the rest are queued or running.
    _wait(lambda: _finished(out / "tasks") >= 3, 180, "three finished tasks")
    victim = cluster.workers[0]
    os.killpg(victim.pid, signal.SIGKILL)
    victim.wait(timeout=30)
    thread.join(timeout=600)
    assert not thread.is_alive(), "the sweep did not finish after a worker was killed"
    assert "error" not in result, result.get("error")
    assert _finished(out / "tasks") == 20
    assert result["table"].to_csv() == serial_table.to_csv()


def test_sweep_resumes_without_recomputing(serial_table, tmp_path, monkeypatch):
    out = str(tmp_path / "resume")
    st.sweep(GRID, client="serial", block=2, out=out, **RUN)
    tasks = sorted(os.listdir(os.path.join(out, "tasks")))
    assert len(tasks) == _finished(os.path.join(out, "tasks")) == 10
    # Lose three tasks and the table, as an interruption would: only those three run again.
    for name in tasks[:3]:
        os.unlink(os.path.join(out, "tasks", name))
    os.unlink(os.path.join(out, "results.csv"))
    calls = []
    real = st.run_block
    monkeypatch.setattr(st, "run_block", lambda task: calls.append(task) or real(task))
    table = st.sweep(GRID, client="serial", block=2, out=out, **RUN)
    assert len(calls) == 3
    assert table.to_csv() == serial_table.to_csv()


def test_ctrl_c_cancels_and_the_same_command_resumes(serial_table, tmp_path):
    out = str(tmp_path / "cli")
    cmd = [sys.executable, "-m", "sharc.study", "sweep", "--grid", "shared.yield_onset=6.0,12.0",
           "--grid", "motion.omega=1.5,2.5", "--users", "4", "--plant", "ideal", "--block", "1",
           "--scheduler", "serial", "--quiet", "--out", out]
    p = subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait(lambda: _finished(os.path.join(out, "tasks")) >= 2, 120, "two finished tasks")
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=120)
    assert p.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    assert not os.path.exists(os.path.join(out, "results.csv"))
    assert not [f for f in os.listdir(os.path.join(out, "tasks")) if not f.endswith(".json")]  # no half-written task
    assert 2 <= _finished(os.path.join(out, "tasks")) < 20
    rerun = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    with open(os.path.join(out, "results.csv")) as f:
        assert f.read() == serial_table.to_csv()


def test_bad_override_is_named_before_anything_runs(tmp_path):
    out = tmp_path / "bad"
    with pytest.raises(st.StudyError, match=r"configuration 1 \(shared.yeild_onset=5\).*shared.yeild_onset"):
        st.sweep([{}, {"shared.yeild_onset": 5}], client="serial", out=str(out), **RUN)
    with pytest.raises(st.StudyError, match="shared.yield_onset: must be below shared.yield_full"):
        st.sweep([{"shared.yield_onset": 30.0}], client="serial", **RUN)
    assert not out.exists()
    cli = subprocess.run([sys.executable, "-m", "sharc.study", "sweep", "--grid", "admittance.damping=200",
                          "--out", str(out)], env=_env(), capture_output=True, text=True, timeout=120)
    assert cli.returncode == 2 and "admittance.damping: expected a list of 3 numbers" in cli.stderr


def test_user_blocks_cross_a_thousand_users_with_their_own_ids():
    # Users 998-1001 straddle the end of the case study's first id range; each keeps its own run.
    ids = [sharc.sim.population_id(u) for u in range(0, 200_000, 7)] + [sharc.sim.population_id(u) for u in
                                                                         range(990, 1010)]
    assert len(set(ids)) == len(set(range(0, 200_000, 7)) | set(range(990, 1010)))
    passive_calibration = range(3000, 3000 + 100_000)   # sharc generate --passive-stats, at most 100 000 users
    generator = range(0, 2000)                          # sharc generate: training and test users
    assert not any(i in passive_calibration or i in generator for i in ids)
    t = st.sweep([{}], first_user=998, users=4, block=3, modes=["shared"], client="serial", trials=1,
                 plant="ideal", progress=False)
    assert [r["population_id"] for r in t.rows] == [2998, 2999, 1_000_000, 1_000_001]
    whole = sharc.sim.case_study(None, users=4, first_user=998, trials=1, plant="ideal", modes=["shared"], threads=2)
    assert [r["force_mean"] for r in t.rows] == whole["shared"]["user_force_mean"]


def test_optuna_study_interrupted_and_resumed_from_sqlite(tmp_path):
    optuna = pytest.importorskip("optuna", reason="Optuna is not installed (Debian: python3-optuna)")
    out = str(tmp_path / "tune")
    db = os.path.join(out, "tune.db")
    cmd = [sys.executable, "-m", "sharc.study", "tune", "--n-trials", "4", "--users", "2", "--plant", "ideal",
           "--scheduler", "serial", "--quiet", "--storage", "sqlite:///" + db, "--out", out,
           "--param", "motion.omega=1:4", "--param", "shared.yield_onset=5:15", "--validate-users", "0"]
    p = subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def complete():
        if not os.path.exists(db):
            return 0
        try:
            s = optuna.load_study(study_name="sharc", storage="sqlite:///" + db)
            return sum(t.state == optuna.trial.TrialState.COMPLETE for t in s.trials)
        except Exception:  # noqa: BLE001  (the study is being created)
            return 0

    _wait(lambda: complete() >= 1, 180, "a complete trial")
    p.send_signal(signal.SIGINT)
    _, stderr = p.communicate(timeout=120)
    assert p.returncode == 130, stderr
    first = optuna.load_study(study_name="sharc", storage="sqlite:///" + db)
    kept = {t.number: (t.params, t.values) for t in first.trials if t.state == optuna.trial.TrialState.COMPLETE}
    assert 1 <= len(kept) < 4
    # Trial 0 is today's configuration.
    assert kept[0][0] == {"motion.omega": 2.0, "shared.yield_onset": 10.0}

    rerun = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr
    study = optuna.load_study(study_name="sharc", storage="sqlite:///" + db)
    complete_trials = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(complete_trials) == 4
    for number, (params, values) in kept.items():
        assert (study.trials[number].params, study.trials[number].values) == (params, values)
    assert os.path.getsize(os.path.join(out, "pareto.png")) > 10_000
    with open(os.path.join(out, "pareto.csv")) as f:
        lines = f.read().splitlines()
    assert lines[0].startswith("trial,pareto,default,motion.omega,shared.yield_onset,force_mean")
    assert len(lines) == 5 and sum(l.split(",")[1] == "1" for l in lines[1:]) >= 1
