"""Population studies of the case study on dask.distributed: sweeps, multi-objective tuning (Optuna) and
one-at-a-time sensitivity screening (docs/TUNING.md, docs/PYTHON.md).

Every simulated user of every configuration is computed alone (sharc.sim.case_study with users=1 and
first_user=u, so a user has the seed and operator it has in any run), in tasks of one configuration,
seed and block of users run with one thread. The table is assembled in a fixed order, so it is the same
bit for bit whatever the cluster, the number of workers or the block size, and equal to a serial run.

    import sharc.study as st
    table = st.sweep(st.grid({"shared.yield_onset": [5, 10], "motion.omega": [1.5, 2.0]}), users=30,
                     out="out/study")          # a LocalCluster, one process per core
    table.rows[0]["force_mean"]

    python3 -m sharc.study sweep --grid shared.yield_onset=5,10 --users 30 --out out/study
    python3 -m sharc.study sweep ... --scheduler tcp://host:8786      # a running dask cluster
"""

import argparse
import contextlib
import copy
import hashlib
import itertools
import json
import math
import os
import signal
import sys
import tempfile

import sharc

# The sections only the shared modes read (H-L control: intention estimation, target prediction, the
# decision layer, the motion generator). A configuration that differs from another only there has the
# same passive-mode runs, so these are computed once (the test checks them against a direct run).
SHARED_ONLY_SECTIONS = ("intention", "targets", "shared", "motion")

# The objectives of tune() (shared mode, mean over users) and the per-user columns they come from.
OBJECTIVES = (("force_mean", "mean force [N]"), ("fight_time", "fight time per trial [s]"),
              ("completion_time", "completion time [s]"))

# The parameters that matter, with the ranges tune() and sensitivity() search by default: the feel
# (damping), the guidance (omega, transition_time), the yield thresholds and override time of the
# decision layer, and the belief's selection threshold. A range on a per-axis parameter sets every axis.
DEFAULT_SPACE = {
    "admittance.damping": (150.0, 400.0),    # N s/m; the authors' 255 in the middle
    "motion.omega": (1.0, 4.0),              # rad/s; approach in ~5/omega s
    "shared.transition_time": (0.05, 0.4),   # s; gamma of Eq. 7
    "shared.yield_onset": (5.0, 15.0),       # N; below yield_full's range, as the controller requires
    "shared.yield_full": (18.0, 40.0),       # N
    "shared.override_time": (0.3, 2.0),      # s
    "targets.belief_select": (0.6, 0.88),    # below targets.belief_switch (0.9)
}


# sensitivity() screens these as well: the intention filter and the paper rule's decision time (under the
# default belief rule it only times an Opposite's restart), which TUNING.md gives rules for.
SENSITIVITY_SPACE = dict(DEFAULT_SPACE, **{
    "intention.posterior_time_constant": (0.02, 0.2),  # s
    "targets.decision_time": (0.05, 0.4),              # s
})

# What sensitivity() reports: the objectives and the target prediction (mean per user of its actions).
SENSITIVITY_METRICS = OBJECTIVES + (("target_prediction_accuracy", "target prediction accuracy"),
                                    ("target_prediction_latency", "prediction latency [s]"))


class StudyError(Exception):
    """A study that cannot run as asked: a bad override, a failed task, a cluster of another build."""


# ----------------------------------------------------------------------------------------------------
# Configurations: dotted YAML keys over a base document.

def grid(axes):
    """Every combination of `axes` ({'shared.yield_onset': [5, 10], ...}), the first key varying slowest."""
    keys = list(axes)
    for k in keys:
        if isinstance(axes[k], (str, bytes)) or not hasattr(axes[k], "__iter__"):
            raise StudyError(f"grid: {k}: expected a list of values, got {axes[k]!r}")
    return [dict(zip(keys, values)) for values in itertools.product(*(list(axes[k]) for k in keys))]


def _load_base(config):
    """The base document as a dict: a path, a dict, or None (config/default.yaml)."""
    if config is None:
        config = sharc.data_path("config/default.yaml")
    if isinstance(config, dict):
        return copy.deepcopy(config)
    import yaml  # python3-yaml, with python3-dask
    with open(os.fspath(config)) as f:
        doc = yaml.safe_load(f) or {}
    if not isinstance(doc, dict):
        raise StudyError(f"{config}: not a YAML mapping")
    return doc


def apply_overrides(base, overrides):
    """`base` (a dict) with dotted keys set: {'shared.yield_onset': 5} sets base['shared']['yield_onset']."""
    doc = copy.deepcopy(base)
    for key, value in overrides.items():
        parts = key.split(".")
        if not key or any(not p for p in parts):
            raise StudyError(f"override {key!r}: expected a dotted key such as shared.yield_onset")
        node = doc
        for i, p in enumerate(parts[:-1]):
            if not isinstance(node.get(p, {}), dict):
                raise StudyError(f"override {key}: {'.'.join(parts[:i + 1])} is a value, not a section")
            node = node.setdefault(p, {})
        node[parts[-1]] = copy.deepcopy(value)
    return doc


def check_configurations(base, configurations):
    """Reads every configuration through the parameter tables before anything runs; the error names the
    configuration and the field."""
    for i, overrides in enumerate(configurations):
        if not isinstance(overrides, dict):
            raise StudyError(f"configuration {i}: expected a dict of dotted keys, got {overrides!r}")
        try:
            sharc.sim.check_config(apply_overrides(base, overrides))
        except (sharc.ConfigError, sharc.InputError, ValueError, TypeError) as e:
            raise StudyError(f"configuration {i} ({_describe(overrides)}): {e}") from None


def _describe(overrides):
    return ", ".join(f"{k}={_text(v)}" for k, v in overrides.items()) or "defaults"


def _text(value):
    """A value as a table cell: numbers to round-trip precision, lists as JSON."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value, separators=(",", ":"))
    return str(value)


def _reaches_passive(key):
    return key.split(".")[0] not in SHARED_ONLY_SECTIONS


def _shared_modes():
    return {m["name"] for m in sharc.sim.modes() if m["shared"]}


# ----------------------------------------------------------------------------------------------------
# Tasks: one configuration, seed and block of users, on one thread.

_BUILD = None


def build_fingerprint():
    """The sharc build a result came from (its extension's bytes): a cached task of another build is
    not reused, and a worker of another build is refused."""
    global _BUILD
    if _BUILD is None:
        h = hashlib.sha256()
        with open(sharc._core.__file__, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
        _BUILD = h.hexdigest()[:16]
    return _BUILD


def _model_identity(model):
    """(what a worker loads, content hash) of the model argument: 'default' stays 'default', so that a
    worker with its build elsewhere loads its own models/default.json; another model is read by path."""
    if model is None:
        return None, "none"
    path = sharc.data_path("models/default.json") if model == "default" else os.path.abspath(os.fspath(model))
    try:
        with open(path, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()[:16]
    except OSError as e:
        raise StudyError(f"model {model}: {e.strerror} ({path})") from None
    return ("default" if model == "default" else path), digest


def _flat_metrics(mode_summary):
    """A mode's summary of one user as flat columns (energy_injected_total, faults_dropouts, ...); the
    lists of a single user (its CI, user_force_mean) say nothing force_mean does not."""
    out = {}
    for k, v in mode_summary.items():
        if isinstance(v, dict):
            for k2, v2 in v.items():
                if k2 not in mode_summary:
                    out[f"{k}_{k2}"] = v2
        elif not isinstance(v, list):
            out[k] = v
    return out


def run_block(task):
    """Runs one task (a dict from _task()) and returns its users' per-mode metrics. Runs on a worker."""
    model = task["model"]
    rows = []
    for user in range(task["first_user"], task["first_user"] + task["users"]):
        s = sharc.sim.case_study(task["doc"], model if model is not None else None, users=1,
                                 trials=task["trials"], seed=task["seed"], first_user=user,
                                 modes=task["modes"], plant=task["plant"], threads=1)
        rows.append({m: _flat_metrics(s[m]) for m in task["modes"]})
    return {"build": build_fingerprint(), "model": _model_identity(model)[1], "users": rows}


def _task(doc, model_path, model_hash, seed, first_user, users, trials, modes, plant):
    task = {"doc": doc, "model": model_path, "model_hash": model_hash, "seed": seed, "first_user": first_user, "users": users,
            "trials": trials, "modes": list(modes), "plant": plant}
    ident = dict(task, model=model_hash, model_hash=None, build=build_fingerprint())
    key = hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:24]
    return key, task


def _atomic_write(path, text):
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, prefix="." + os.path.basename(path) + ".")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


class _Journal:
    """Finished tasks, one JSON file each (written atomically): an interrupted study resumes from them."""

    def __init__(self, directory):
        self.dir = directory
        if directory:
            os.makedirs(directory, exist_ok=True)

    def get(self, key):
        if not self.dir:
            return None
        path = os.path.join(self.dir, key + ".json")
        try:
            with open(path) as f:
                return json.load(f)
        except FileNotFoundError:
            return None
        except (OSError, ValueError):
            return None  # an unreadable entry is computed again

    def put(self, key, result):
        if self.dir:
            _atomic_write(os.path.join(self.dir, key + ".json"), json.dumps(result))


def make_client(scheduler=None, workers=None):
    """A dask.distributed Client: of the cluster at `scheduler` (tcp://host:8786), or of a LocalCluster
    with `workers` single-threaded processes (default: one per core)."""
    import logging

    from distributed import Client, LocalCluster
    if scheduler:
        try:
            return Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as e:
            raise StudyError(f"--scheduler {scheduler}: cannot connect ({e})") from None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster)


class ProcessCluster:
    """A dask cluster of separate processes on this machine, started as on several machines: `dask scheduler`
    on 127.0.0.1 (a free port, read back from its scheduler file) and `workers` `dask worker` processes
    with one thread each and no nanny (a killed worker is gone), connected by address, each in its own
    session (the kernel's autogroup scheduler gives a session, not a process, its share of the CPUs).
    `nice` (0-19) lowers every process's session priority. For the tests and the benchmark."""

    def __init__(self, workers, directory, nice=0):
        import subprocess
        import time
        self.directory = directory
        self.nice = nice
        os.makedirs(directory, exist_ok=True)
        self._subprocess = subprocess
        self.procs = []
        file = os.path.join(directory, "scheduler.json")
        with contextlib.suppress(FileNotFoundError):
            os.unlink(file)
        self._start([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                     "--no-dashboard", "--scheduler-file", file], "scheduler")
        end = time.monotonic() + 60
        self.address = None
        while self.address is None:
            with contextlib.suppress(OSError, ValueError, KeyError):
                with open(file) as f:
                    self.address = json.load(f)["address"]
            if self.address is None:
                if time.monotonic() > end or self.procs[0].poll() is not None:
                    self.close()
                    raise StudyError(f"dask scheduler did not start (see {directory}/scheduler.log)")
                time.sleep(0.2)
        self.workers = [self._start([sys.executable, "-m", "distributed.cli.dask_worker", self.address,
                                     "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1",
                                     "--name", f"w{i}"], f"worker{i}") for i in range(workers)]

    def _start(self, cmd, name):
        env = dict(os.environ)
        here = os.path.dirname(os.path.dirname(os.path.abspath(sharc.__file__)))
        env["PYTHONPATH"] = os.pathsep.join(p for p in (here, env.get("PYTHONPATH", "")) if p)
        with open(os.path.join(self.directory, name + ".log"), "w") as log:
            p = self._subprocess.Popen(cmd, env=env, stdout=log, stderr=self._subprocess.STDOUT,
                                       start_new_session=True)
        if self.nice:
            with contextlib.suppress(OSError):
                with open(f"/proc/{p.pid}/autogroup", "w") as f:
                    f.write(str(self.nice))
            with contextlib.suppress(OSError):
                os.setpriority(os.PRIO_PROCESS, p.pid, self.nice)
        self.procs.append(p)
        return p

    def client(self, timeout=120):
        from distributed import Client
        c = Client(self.address, timeout=60)
        c.wait_for_workers(len(self.workers), timeout=timeout)
        return c

    def close(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except self._subprocess.TimeoutExpired:
                p.kill()
                p.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _close(client):
    cluster = getattr(client, "cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


class Runner:
    """Runs task sets: serially in this process (client='serial'), or on a dask.distributed Client
    (given, or made by make_client() and closed with the runner)."""

    def __init__(self, client=None, scheduler=None, workers=None, progress=True):
        self.serial = client == "serial"
        self.own = False
        self.client = None
        if not self.serial:
            if client is None:
                client = make_client(scheduler, workers)
                self.own = True
            self.client = client
        self.progress = progress

    def close(self):
        if self.own and self.client is not None:
            _close(self.client)
            self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def submit(self, key, task):
        """A future of one task (dask), or the task itself (serial)."""
        if self.serial:
            return (key, task)
        return self.client.submit(run_block, task, key="sharc-" + key, pure=False)

    def run(self, tasks, journal, desc="tasks"):
        """Results of `tasks` ({key: task}), from the journal where it has them. Ctrl-C cancels the
        futures; finished tasks stay in the journal."""
        results, todo = {}, {}
        for key, task in tasks.items():
            cached = journal.get(key)
            if cached is not None and cached.get("build") == build_fingerprint():
                results[key] = cached
            else:
                todo[key] = task
        bar = _bar(len(tasks), len(results), desc, self.progress)
        try:
            if self.serial:
                for key in sorted(todo):
                    results[key] = self._finish(key, run_block(todo[key]), journal, bar, todo[key])
            else:
                from distributed import as_completed
                futures = {self.submit(key, task): key for key, task in todo.items()}
                try:
                    for future in as_completed(list(futures)):
                        key = futures[future]
                        try:
                            result = future.result()
                        except Exception as e:
                            raise StudyError(f"task {key} ({_task_text(todo[key])}) failed: {e}") from e
                        results[key] = self._finish(key, result, journal, bar, todo[key])
                finally:
                    pending = [f for f in futures if not f.done()]
                    if pending:
                        self.client.cancel(pending)
        finally:
            if bar is not None:
                bar.close()
        return results

    @staticmethod
    def _finish(key, result, journal, bar, task):
        if result.get("build") != build_fingerprint():
            raise StudyError(f"task {key}: a worker runs another sharc build ({result.get('build')}, here "
                             f"{build_fingerprint()}); every worker needs the same build")
        if result.get("model") != task["model_hash"]:
            raise StudyError(f"task {key}: a worker loaded another model ({task['model']}: {result.get('model')}, "
                             f"here {task['model_hash']})")
        journal.put(key, result)
        if bar is not None:
            bar.update(1)
        return result


def _task_text(task):
    return (f"seed {task['seed']}, users {task['first_user']}-{task['first_user'] + task['users'] - 1}, "
            f"modes {','.join(task['modes'])}")


def _bar(total, done, desc, enabled, unit="task"):
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=done, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True)


# ----------------------------------------------------------------------------------------------------
# Sweeps.

class Table:
    """The tidy table: one row per configuration x seed x mode x user, in that order."""

    def __init__(self, columns, rows):
        self.columns = columns
        self.rows = rows

    def to_csv(self):
        lines = [",".join(self.columns)]
        for r in self.rows:
            lines.append(",".join(_csv_cell(_text(r.get(c))) for c in self.columns))
        return "\n".join(lines) + "\n"

    def write(self, path):
        """Writes the CSV atomically (a reader sees the old file or the new one, never half)."""
        _atomic_write(path, self.to_csv())

    def select(self, **where):
        return [r for r in self.rows if all(r.get(k) == v for k, v in where.items())]


def _csv_cell(text):
    return '"' + text.replace('"', '""') + '"' if any(c in text for c in ',"\n') else text


def _plan(base, configurations, *, model, users, first_user, trials, seeds, modes, plant, block):
    """The tasks of a sweep and, per (configuration, seed, mode), the keys of its blocks in user order."""
    if users < 1:
        raise StudyError(f"users: must be >= 1, got {users}")
    if first_user < 0:
        raise StudyError(f"first_user: must be >= 0, got {first_user}")
    if trials < 1:
        raise StudyError(f"trials: must be >= 1, got {trials}")
    if block < 1:
        raise StudyError(f"block: must be >= 1, got {block}")
    if not seeds:
        raise StudyError("seeds: at least one seed")
    known = {m["name"] for m in sharc.sim.modes()}
    for m in modes:
        if m not in known:
            raise StudyError(f"mode {m!r} is not one of {', '.join(sorted(known))}")
    if not configurations:
        raise StudyError("no configuration to run")
    check_configurations(base, configurations)
    shared = _shared_modes()
    shared_modes = [m for m in modes if m in shared]
    other_modes = [m for m in modes if m not in shared]
    model_path, model_hash = _model_identity(model)
    tasks, layout = {}, {}
    for ci, overrides in enumerate(configurations):
        doc = apply_overrides(base, overrides)
        # The passive modes' runs: the same for every configuration with the same non-shared overrides.
        passive_doc = apply_overrides(base, {k: v for k, v in overrides.items() if _reaches_passive(k)})
        for seed in seeds:
            for group, group_doc in ((shared_modes, doc), (other_modes, passive_doc)):
                if not group:
                    continue
                keys = []
                for b0 in range(first_user, first_user + users, block):
                    n = min(block, first_user + users - b0)
                    key, task = _task(group_doc, model_path, model_hash, seed, b0, n, trials, group, plant)
                    tasks[key] = task
                    keys.append(key)
                for m in group:
                    layout[(ci, seed, m)] = keys
    return tasks, layout


def _assemble(configurations, layout, results, *, seeds, modes, trials):
    override_keys = []
    for c in configurations:
        for k in c:
            if k not in override_keys:
                override_keys.append(k)
    rows, metric_names = [], []
    for ci, overrides in enumerate(configurations):
        for seed in seeds:
            for mode in modes:
                for key in layout[(ci, seed, mode)]:
                    res = results[key]
                    first = res["first_user"]
                    for i, per_mode in enumerate(res["users"]):
                        metrics = per_mode[mode]
                        for name in metrics:
                            if name not in metric_names:
                                metric_names.append(name)
                        row = {"config": ci}
                        row.update({k: overrides.get(k) for k in override_keys})
                        row.update(seed=seed, mode=mode, user=first + i, population_id=sharc.sim.population_id(first + i),
                                   trials=trials)
                        row.update(metrics)
                        rows.append(row)
    fixed = ["config", *override_keys, "seed", "mode", "user", "population_id", "trials"]
    return Table(fixed + sorted(n for n in metric_names if n not in fixed), rows)


def sweep(configurations, *, config=None, model="default", users=4, first_user=0, trials=1, seeds=(1,),
          modes=("shared", "passive"), plant="mujoco", block=4, client=None, scheduler=None, workers=None,
          out=None, progress=True):
    """Runs every configuration (dicts of dotted keys over `config`) on users first_user .. first_user +
    users - 1, `trials` each, for every seed and mode. Returns the Table; with `out` (a directory) writes
    out/results.csv and keeps finished tasks in out/tasks, so that the same call resumes.

    client: a dask.distributed Client, 'serial' (this process, in order) or None (a LocalCluster with
    `workers` processes, default one per core, or the cluster at `scheduler`)."""
    base = _load_base(config)
    configurations = [dict(c) for c in configurations]
    seeds = [int(s) for s in seeds]
    tasks, layout = _plan(base, configurations, model=model, users=users, first_user=first_user, trials=trials,
                          seeds=seeds, modes=modes, plant=plant, block=block)
    journal = _Journal(os.path.join(out, "tasks") if out else None)
    with Runner(client, scheduler, workers, progress) as runner:
        raw = runner.run(tasks, journal, desc="sweep")
    results = {k: dict(raw[k], first_user=tasks[k]["first_user"]) for k in tasks}
    table = _assemble(configurations, layout, results, seeds=seeds, modes=list(modes), trials=trials)
    if out:
        table.write(os.path.join(out, "results.csv"))
    return table


def mean(values):
    values = list(values)
    return math.fsum(values) / len(values) if values else float("nan")


def std(values):
    values = list(values)
    if len(values) < 2:
        return 0.0
    m = mean(values)
    return math.sqrt(math.fsum((v - m) ** 2 for v in values) / (len(values) - 1))


def summarise(table, mode="shared", metrics=tuple(k for k, _ in OBJECTIVES)):
    """Per configuration (and seed): the mean over users of each metric; fight time per trial."""
    out = {}
    for r in table.rows:
        if r["mode"] != mode:
            continue
        out.setdefault((r["config"], r["seed"]), []).append(r)
    return {k: {m: mean(_per_trial(r, m) for r in rows) for m in metrics} for k, rows in out.items()}


def _per_trial(row, metric):
    # fight_time is summed over a user's trials; the others are means over them already.
    return row[metric] / row["trials"] if metric == "fight_time" else row[metric]


# ----------------------------------------------------------------------------------------------------
# Parameter spaces.

def _parameter_table():
    return {p["key"]: p for p in sharc.Config.parameters()}


def _default_value(key, table):
    if key not in table:
        raise StudyError(f"{key}: not a parameter of the controller's tables (docs/PARAMETERS.md)")
    v = table[key]["value"]
    return v[0] if isinstance(v, list) else v


def _as_value(key, x, table):
    """x for `key`: every axis of a per-axis parameter."""
    v = table[key]["value"]
    return [x] * len(v) if isinstance(v, list) else x


def parse_space(items, default=None):
    """['motion.omega=1:4', ...] as {'motion.omega': (1.0, 4.0)}; an empty list: `default` (DEFAULT_SPACE)."""
    if not items:
        return dict(default or DEFAULT_SPACE)
    space = {}
    for item in items:
        key, sep, rng = item.partition("=")
        lo, sep2, hi = rng.partition(":")
        try:
            if not sep or not sep2:
                raise ValueError
            space[key.strip()] = (float(lo), float(hi))
        except ValueError:
            raise StudyError(f"--param {item!r}: expected key=low:high (motion.omega=1:4)") from None
    return space


def _check_space(space):
    table = _parameter_table()
    for key, (lo, hi) in space.items():
        _default_value(key, table)
        if not (lo < hi):
            raise StudyError(f"{key}: range {lo}:{hi} is empty")
    return table


# ----------------------------------------------------------------------------------------------------
# Tuning with Optuna.

def _trial_overrides(params, table):
    return {k: _as_value(k, v, table) for k, v in params.items()}


def tune(space=None, *, n_trials=40, users=60, first_user=0, trials=1, seed=1, config=None, model="default",
         plant="mujoco", block=4, storage="sqlite:///tune.db", study_name="sharc", sampler_seed=0, parallel=None,
         client=None, scheduler=None, workers=None, out=None, progress=True, validate_users=None,
         validate_seeds=(101, 102, 103), validate_first_user=100_000, validate_plant=None):
    """Minimises mean force, fight time and completion time of the shared mode over `space` ({key: (low,
    high)}, DEFAULT_SPACE by default) with Optuna's multi-objective TPE. Each trial runs its population
    (users first_user.., `trials` each, `seed`) as a task set on the cluster; up to `parallel` trials at
    once. The study lives in `storage` and resumes there; trials an interruption left running are run
    again (their finished tasks come from out/tasks). Trial 0 is today's configuration.

    With `out`: out/pareto.csv, out/pareto.png, and the validation (validation.csv, validation.json) of
    the chosen Pareto configuration and the default on users and seeds the study never saw (and on
    `validate_plant`, default `plant`)."""
    import optuna
    from optuna.trial import TrialState

    space = dict(space or DEFAULT_SPACE)
    table = _check_space(space)
    base = _load_base(config)
    default_params = {k: float(_default_value(k, table)) for k in space}
    for k, (lo, hi) in space.items():
        if not lo <= default_params[k] <= hi:
            raise StudyError(f"{k}: the default {default_params[k]} is outside the range {lo}:{hi}")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=sampler_seed, n_startup_trials=10)
    if storage.startswith("sqlite:///"):
        d = os.path.dirname(os.path.abspath(storage[len("sqlite:///"):]))
        os.makedirs(d, exist_ok=True)
    study = optuna.create_study(storage=storage, study_name=study_name, directions=["minimize"] * len(OBJECTIVES),
                                sampler=sampler, load_if_exists=True)
    study.set_user_attr("space", {k: list(v) for k, v in space.items()})
    study.set_user_attr("population", {"users": users, "first_user": first_user, "trials": trials, "seed": seed,
                                       "plant": plant})
    # Trials an interruption left running: failed, and their parameters queued again.
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(t.number, state=TrialState.FAIL)
        study.enqueue_trial(t.params)
    if not study.trials:
        study.enqueue_trial(default_params)
    journal = _Journal(os.path.join(out, "tasks") if out else None)

    def complete():
        return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))

    with Runner(client, scheduler, workers, progress=False) as runner:
        slots = parallel or max(2, _worker_count(runner))
        bar = _bar(n_trials, min(complete(), n_trials), "tune", progress, unit="trial")
        in_flight = {}  # trial number -> (trial, {future or key: task key}, layout)
        try:
            while complete() + len(in_flight) < n_trials or in_flight:
                while complete() + len(in_flight) < n_trials and len(in_flight) < slots:
                    trial = study.ask()
                    params = {k: trial.suggest_float(k, lo, hi) for k, (lo, hi) in space.items()}
                    overrides = _trial_overrides(params, table)
                    tasks, layout = _plan(base, [overrides], model=model, users=users, first_user=first_user,
                                          trials=trials, seeds=[seed], modes=["shared"], plant=plant, block=block)
                    in_flight[trial.number] = (trial, overrides, tasks, layout)
                # Every in-flight trial's tasks go to the cluster at once; the first trial to finish is told.
                trial, overrides, tasks, layout, results = _run_first(runner, in_flight, journal)
                table_t = _assemble([overrides], layout, results, seeds=[seed], modes=["shared"], trials=trials)
                values = summarise(table_t)[(0, seed)]
                for k, v in values.items():
                    trial.set_user_attr(k, v)
                study.tell(trial, [values[k] for k, _ in OBJECTIVES])
                del in_flight[trial.number]
                if bar is not None:
                    bar.update(1)
        except BaseException:
            # Interrupted: the trials in flight stay RUNNING in the storage and are run again on resume.
            pending = [f for f in runner.__dict__.get("_tune_futures", {}).values() if not isinstance(f, dict)]
            if pending:
                runner.client.cancel(pending)
            raise
        finally:
            if bar is not None:
                bar.close()
        front = pareto_front(study)
        if out:
            write_front(study, front, default_params, out)
            if validate_users != 0:
                validate(study, front, default_params, space, base=base, model=model,
                         plant=validate_plant or plant,
                         users=validate_users or users, first_user=validate_first_user, seeds=validate_seeds,
                         trials=trials, runner=runner, journal=journal, out=out, progress=progress)
    return study


def _worker_count(runner):
    if runner.serial:
        return 1
    try:
        return sum(w.get("nthreads", 1) for w in runner.client.scheduler_info()["workers"].values())
    except Exception:  # noqa: BLE001  (a cluster that does not say: two at a time)
        return 2


def _run_first(runner, in_flight, journal):
    """Runs the tasks of the trials in flight until one trial has all its results; returns it."""
    if runner.serial:
        number = min(in_flight)
        trial, overrides, tasks, layout = in_flight[number]
        results = runner.run(tasks, journal, desc=f"trial {number}")
        return trial, overrides, tasks, layout, {k: dict(results[k], first_user=tasks[k]["first_user"]) for k in tasks}
    from distributed import wait
    state = runner.__dict__.setdefault("_tune_futures", {})
    done = {}
    for number, (trial, overrides, tasks, layout) in in_flight.items():
        for key, task in tasks.items():
            if key in state:
                continue
            cached = journal.get(key)
            if cached is not None and cached.get("build") == build_fingerprint():
                state[key] = cached
            else:
                state[key] = runner.submit(key, task)
    while True:
        for number in sorted(in_flight):
            trial, overrides, tasks, layout = in_flight[number]
            if all(isinstance(state[k], dict) for k in tasks):
                results = {k: dict(state[k], first_user=tasks[k]["first_user"]) for k in tasks}
                for k in tasks:
                    done[k] = state.pop(k)
                return trial, overrides, tasks, layout, results
        pending = [f for f in state.values() if not isinstance(f, dict)]
        finished, _ = wait(pending, return_when="FIRST_COMPLETED")
        for key, f in list(state.items()):
            if not isinstance(f, dict) and f in finished:
                try:
                    result = f.result()
                except Exception as e:
                    raise StudyError(f"task {key} failed: {e}") from e
                state[key] = Runner._finish(key, result, journal, None, _task_of(in_flight, key))


def _task_of(in_flight, key):
    for _, _, tasks, _ in in_flight.values():
        if key in tasks:
            return tasks[key]
    raise KeyError(key)


def pareto_front(study):
    from optuna.trial import TrialState
    return sorted((t for t in study.best_trials if t.state == TrialState.COMPLETE), key=lambda t: t.values[0])


def _default_trial(study, default_params):
    from optuna.trial import TrialState
    for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        if all(abs(t.params.get(k, math.nan) - v) <= 1e-12 * max(1.0, abs(v)) for k, v in default_params.items()):
            return t
    return None


def write_front(study, front, default_params, out):
    """out/pareto.csv (every complete trial, pareto = 1 on the front) and out/pareto.png."""
    from optuna.trial import TrialState
    keys = list(default_params)
    complete = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    on_front = {t.number for t in front}
    default = _default_trial(study, default_params)
    cols = ["trial", "pareto", "default", *keys, *(k for k, _ in OBJECTIVES)]
    lines = [",".join(cols)]
    for t in sorted(complete, key=lambda t: t.number):
        cells = [str(t.number), "1" if t.number in on_front else "0", "1" if default is t or
                 (default is not None and default.number == t.number) else "0"]
        cells += [repr(t.params[k]) for k in keys] + [repr(v) for v in t.values]
        lines.append(",".join(cells))
    _atomic_write(os.path.join(out, "pareto.csv"), "\n".join(lines) + "\n")
    plot_front(complete, on_front, default, os.path.join(out, "pareto.png"), study.user_attrs.get("population", {}))


def plot_front(trials, on_front, default, path, population):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.2), dpi=120)
    others = [t for t in trials if t.number not in on_front]
    front = sorted((t for t in trials if t.number in on_front), key=lambda t: t.values[0])
    times = [t.values[2] for t in trials]
    vmin, vmax = min(times), max(times)
    ax.scatter([t.values[0] for t in others], [t.values[1] for t in others], c=[t.values[2] for t in others],
               cmap="viridis", vmin=vmin, vmax=vmax, s=22, alpha=0.45, marker="o", label="dominated trial")
    sc = ax.scatter([t.values[0] for t in front], [t.values[1] for t in front], c=[t.values[2] for t in front],
                    cmap="viridis", vmin=vmin, vmax=vmax, s=70, edgecolors="black", linewidths=0.8,
                    label="Pareto front (all three objectives)")
    if default is not None:
        ax.scatter([default.values[0]], [default.values[1]], marker="*", s=380, facecolors="none",
                   edgecolors="red", linewidths=1.8, label=f"default configuration (trial {default.number})")
    for t in front:
        ax.annotate(str(t.number), (t.values[0], t.values[1]), textcoords="offset points", xytext=(5, 4), fontsize=7)
    fig.colorbar(sc, ax=ax, label="completion time per trial [s]")
    ax.set_xlabel("mean operator force, shared mode [N]")
    ax.set_ylabel("fight time per trial (> 20 N while assisted) [s]")
    who = f"{population.get('users', '?')} users x {population.get('trials', '?')} trial, seed {population.get('seed', '?')}"
    ax.set_title(f"Tuning the shared controller: {len(trials)} trials, {who}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def choose(front, default):
    """The front's configuration to validate: among those better than the default on force and fight
    time, the one with the largest smaller relative gain; else the one closest to the default."""
    if default is None or not front:
        return front[0] if front else None
    f0, t0 = default.values[0], default.values[1]
    better = [t for t in front if t.number != default.number and t.values[0] < f0 and t.values[1] < t0]
    if better:
        return max(better, key=lambda t: min((f0 - t.values[0]) / f0, (t0 - t.values[1]) / max(t0, 1e-9)))
    others = [t for t in front if t.number != default.number]
    if not others:
        return None
    return min(others, key=lambda t: math.hypot((t.values[0] - f0) / f0, (t.values[1] - t0) / max(t0, 1e-9)))


def validate(study, front, default_params, space, *, base, model, plant, users, first_user, seeds, trials,
             runner, journal, out, progress=True):
    """Runs the chosen Pareto configuration and the default on users and seeds the study never saw;
    writes out/validation.csv (per user) and out/validation.json (per seed, mean and seed-to-seed spread)."""
    table = _parameter_table()
    default = _default_trial(study, default_params)
    chosen = choose(front, default)
    report = {"chosen_trial": None if chosen is None else chosen.number,
              "default_trial": None if default is None else default.number,
              "users": users, "first_user": first_user, "seeds": list(seeds), "trials": trials, "plant": plant}
    if chosen is None:
        report["note"] = "the front holds the default configuration only"
        _atomic_write(os.path.join(out, "validation.json"), json.dumps(report, indent=2) + "\n")
        return report
    configurations = [_trial_overrides(default_params, table), _trial_overrides(chosen.params, table)]
    tasks, layout = _plan(base, configurations, model=model, users=users, first_user=first_user, trials=trials,
                          seeds=list(seeds), modes=["shared", "passive"], plant=plant, block=4)
    raw = runner.run(tasks, journal, desc="validation") if runner.serial else _run_tasks(runner, tasks, journal, progress)
    results = {k: dict(raw[k], first_user=tasks[k]["first_user"]) for k in tasks}
    t = _assemble(configurations, layout, results, seeds=list(seeds), modes=["shared", "passive"], trials=trials)
    t.write(os.path.join(out, "validation.csv"))
    per_seed = summarise(t)
    passive = summarise(t, mode="passive")
    for ci, name in ((0, "default"), (1, "chosen")):
        entry = {"params": default_params if ci == 0 else chosen.params,
                 "tuning": dict(zip((k for k, _ in OBJECTIVES), (default if ci == 0 else chosen).values))
                 if (default is not None or ci == 1) else None}
        for k, _ in OBJECTIVES:
            vals = [per_seed[(ci, s)][k] for s in seeds]
            entry[k] = {"per_seed": vals, "mean": mean(vals), "seed_std": std(vals)}
        entry["passive"] = {k: mean(passive[(ci, s)][k] for s in seeds) for k, _ in OBJECTIVES}
        report[name] = entry
    # Paired over seeds: chosen - default, against the seeds' spread of that difference.
    report["difference"] = {}
    for k, _ in OBJECTIVES:
        diffs = [per_seed[(1, s)][k] - per_seed[(0, s)][k] for s in seeds]
        spread = max(report["default"][k]["seed_std"], report["chosen"][k]["seed_std"])
        report["difference"][k] = {"per_seed": diffs, "mean": mean(diffs), "seed_spread": spread,
                                   "beyond_spread": bool(mean(diffs) < 0 and -mean(diffs) > spread)}
    report["beats_default"] = bool(report["difference"]["force_mean"]["beyond_spread"] and
                                   report["difference"]["fight_time"]["beyond_spread"])
    _atomic_write(os.path.join(out, "validation.json"), json.dumps(report, indent=2) + "\n")
    return report


def _run_tasks(runner, tasks, journal, progress):
    saved = runner.progress
    runner.progress = progress
    try:
        return runner.run(tasks, journal, desc="validation")
    finally:
        runner.progress = saved


# ----------------------------------------------------------------------------------------------------
# Sensitivity: one parameter at a time.

def sensitivity(space=None, *, users=100, first_user=0, trials=1, seed=1, config=None, model="default",
                plant="mujoco", block=4, client=None, scheduler=None, workers=None, out=None, progress=True):
    """One-at-a-time screening: the default configuration, and each parameter of `space` (SENSITIVITY_SPACE)
    at its range's low and high end, the others at their defaults, on the same users. Returns the effects:
    per parameter and metric the paired per-user change against the default (mean and 95 % interval).
    With `out`: results.csv (the sweep), effects.csv and sensitivity.png."""
    space = dict(space or SENSITIVITY_SPACE)
    table = _check_space(space)
    configurations = [{}]
    for k, (lo, hi) in space.items():
        configurations += [{k: _as_value(k, lo, table)}, {k: _as_value(k, hi, table)}]
    t = sweep(configurations, config=config, model=model, users=users, first_user=first_user, trials=trials,
              seeds=[seed], modes=("shared", "passive"), plant=plant, block=block, client=client,
              scheduler=scheduler, workers=workers, out=out, progress=progress)
    effects = _effects(t, space, table, seed)
    if out:
        cols = ["parameter", "default", "value", "end", "metric", "baseline", "change", "change_ci95", "change_pct"]
        lines = [",".join(cols)]
        for e in effects:
            lines.append(",".join(_csv_cell(_text(e[c])) for c in cols))
        _atomic_write(os.path.join(out, "effects.csv"), "\n".join(lines) + "\n")
        plot_effects(effects, space, os.path.join(out, "sensitivity.png"), users, trials)
    return effects


def _effects(t, space, table, seed):
    by = {}
    for r in t.rows:
        if r["mode"] == "shared" and r["seed"] == seed:
            by.setdefault(r["config"], {})[r["user"]] = r
    base = by[0]
    effects = []
    for i, (k, (lo, hi)) in enumerate(space.items()):
        for end, ci, value in (("low", 1 + 2 * i, lo), ("high", 2 + 2 * i, hi)):
            for m, _ in SENSITIVITY_METRICS:
                diffs = [_per_trial(by[ci][u], m) - _per_trial(base[u], m) for u in sorted(base)]
                b = mean(_per_trial(base[u], m) for u in base)
                d = mean(diffs)
                half = 1.96 * std(diffs) / math.sqrt(len(diffs))
                effects.append({"parameter": k, "default": _default_value(k, table), "value": value, "end": end,
                                "metric": m, "baseline": b, "change": d, "change_ci95": half,
                                "change_pct": 100.0 * d / b if b else float("nan")})
    return effects


def plot_effects(effects, space, path, users, trials):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(space)
    fig, axes = plt.subplots(1, len(SENSITIVITY_METRICS), figsize=(19, 0.5 * len(keys) + 2.2), dpi=100,
                             sharey=True)
    for ax, (m, label) in zip(axes, SENSITIVITY_METRICS):
        for j, k in enumerate(keys):
            y = len(keys) - 1 - j
            for end, colour, dy in (("low", "tab:blue", 0.18), ("high", "tab:orange", -0.18)):
                e = next(e for e in effects if e["parameter"] == k and e["end"] == end and e["metric"] == m)
                ax.barh(y + dy, e["change"], height=0.34, color=colour, xerr=e["change_ci95"], capsize=2,
                        label=f"at the range's {end} end" if j == 0 else None)
        base = next(e["baseline"] for e in effects if e["metric"] == m)
        ax.axvline(0.0, color="black", linewidth=0.8)
        ax.set_xlabel(f"change of {label}\n(default {base:.3g}; mean over users, 95 % interval)", fontsize=9)
        ax.grid(True, axis="x", alpha=0.3)
    axes[0].set_yticks(range(len(keys)))
    axes[0].set_yticklabels([f"{k} [{space[k][0]:g}, {space[k][1]:g}]" for k in reversed(keys)], fontsize=8)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper right", fontsize=8, ncol=2)
    fig.suptitle(f"One-at-a-time sensitivity of the shared mode: {users} users x {trials} trial, paired against "
                 f"the default configuration", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# ----------------------------------------------------------------------------------------------------
# The command line.

def _split_values(text):
    """'5,10,[1,2]' -> ['5', '10', '[1,2]']: commas inside brackets stay."""
    out, depth, cur = [], 0, ""
    for c in text:
        if c in "[{":
            depth += 1
        elif c in "]}":
            depth -= 1
        if c == "," and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += c
    out.append(cur)
    return [v.strip() for v in out]


def _value(text, where):
    import yaml
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise StudyError(f"{where}: {text!r} is not a YAML value ({e})") from None


def parse_grid(grid_items, set_items=()):
    """--grid key=v1,v2 ... (a product) and --set key=v (on every configuration) as configurations."""
    axes = {}
    for item in grid_items:
        key, sep, values = item.partition("=")
        if not sep or not key.strip():
            raise StudyError(f"--grid {item!r}: expected key=value1,value2,... (shared.yield_onset=5,10)")
        axes[key.strip()] = [_value(v, f"--grid {key}") for v in _split_values(values)]
    fixed = {}
    for item in set_items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise StudyError(f"--set {item!r}: expected key=value")
        fixed[key.strip()] = _value(value, f"--set {key}")
    configurations = grid(axes) if axes else [{}]
    return [dict(fixed, **c) for c in configurations]


def _common(p, users):
    p.add_argument("--config", help="base YAML configuration (default: config/default.yaml)")
    p.add_argument("--model", default="default", help="classifier model JSON (default: models/default.json); 'none'")
    p.add_argument("--users", type=int, default=users, help=f"simulated users (default {users})")
    p.add_argument("--first-user", type=int, default=0, help="index of the first user (default 0)")
    p.add_argument("--trials", type=int, default=1, help="trials per user and mode (default 1)")
    p.add_argument("--plant", default="mujoco", choices=["mujoco", "ideal"], help="the simulated robot")
    p.add_argument("--block", type=int, default=4, help="users per task (default 4); the table does not depend on it")
    p.add_argument("--scheduler", help="address of a running dask scheduler (tcp://host:8786); 'serial': this "
                                       "process, in order; default: a LocalCluster, one process per core")
    p.add_argument("--workers", type=int, help="processes of the LocalCluster (default: one per core)")
    p.add_argument("--out", required=True, help="output directory (resumes from its tasks/ when run again)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _runner_args(a):
    if a.scheduler == "serial":
        return {"client": "serial"}
    return {"scheduler": a.scheduler, "workers": a.workers}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m sharc.study", description=(
        "Population studies of the case study on dask.distributed (docs/TUNING.md): sweeps of configuration "
        "overrides, multi-objective tuning with Optuna, one-at-a-time sensitivity."))
    sub = parser.add_subparsers(dest="command", required=True)
    ps = sub.add_parser("sweep", help="a grid of dotted-key overrides; out/results.csv, one row per "
                                      "configuration x seed x mode x user")
    ps.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2",
                    help="values of one dotted key (shared.yield_onset=5,10); several: their product")
    ps.add_argument("--set", action="append", default=[], metavar="KEY=V", help="a value on every configuration")
    ps.add_argument("--seeds", default="1", help="comma-separated seeds (default 1)")
    ps.add_argument("--modes", default="shared,passive", help="comma-separated modes (default shared,passive)")
    _common(ps, 4)
    pt = sub.add_parser("tune", help="Optuna: minimise mean force, fight time and completion time; out/pareto.csv, "
                                     "out/pareto.png, out/validation.json")
    pt.add_argument("--param", action="append", default=[], metavar="KEY=LOW:HIGH",
                    help="a parameter and its range (several; default: " + ", ".join(
                        f"{k}={lo:g}:{hi:g}" for k, (lo, hi) in DEFAULT_SPACE.items()) + ")")
    pt.add_argument("--n-trials", type=int, default=40, help="complete Optuna trials to reach (default 40)")
    pt.add_argument("--seed", type=int, default=1, help="case-study seed of the trials (default 1)")
    pt.add_argument("--storage", default="sqlite:///tune.db",
                    help="Optuna storage (default sqlite:///tune.db; an RDB URL such as "
                         "postgresql://user@host/db for a study shared between sessions)")
    pt.add_argument("--study-name", default="sharc", help="study name in the storage (default sharc)")
    pt.add_argument("--sampler-seed", type=int, default=0, help="seed of the TPE sampler (default 0)")
    pt.add_argument("--parallel", type=int, help="trials in flight at once (default: the cluster's threads, >= 2)")
    pt.add_argument("--validate-users", type=int, help="users of the validation (default: --users; 0: none)")
    pt.add_argument("--validate-seeds", default="101,102,103", help="seeds of the validation (default 101,102,103)")
    pt.add_argument("--validate-first-user", type=int, default=100_000,
                    help="first user of the validation (default 100000: users the study never saw)")
    pt.add_argument("--validate-plant", choices=["mujoco", "ideal"], help="plant of the validation (default: --plant)")
    _common(pt, 60)
    pv = sub.add_parser("sensitivity", help="one parameter at a time at its range's ends; out/effects.csv, "
                                            "out/sensitivity.png")
    pv.add_argument("--param", action="append", default=[], metavar="KEY=LOW:HIGH",
                    help="a parameter and its range (several; default: those of tune, and " +
                         ", ".join(f"{k}={lo:g}:{hi:g}" for k, (lo, hi) in SENSITIVITY_SPACE.items()
                                   if k not in DEFAULT_SPACE) + ")")
    pv.add_argument("--seed", type=int, default=1, help="case-study seed (default 1)")
    _common(pv, 100)
    a = parser.parse_args(argv)
    model = None if a.model == "none" else a.model
    try:
        if a.command == "sweep":
            configurations = parse_grid(a.grid, a.set)
            seeds = [int(s) for s in _split_values(a.seeds)]
            t = sweep(configurations, config=a.config, model=model, users=a.users, first_user=a.first_user,
                      trials=a.trials, seeds=seeds, modes=_split_values(a.modes), plant=a.plant, block=a.block,
                      out=a.out, progress=not a.quiet, **_runner_args(a))
            print(f"{len(t.rows)} rows ({len(configurations)} configurations x {len(seeds)} seeds x modes x "
                  f"{a.users} users): {os.path.join(a.out, 'results.csv')}")
            for (ci, seed), v in sorted(summarise(t).items()):
                print(f"  config {ci} ({_describe(configurations[ci])}), seed {seed}: " +
                      ", ".join(f"{k} {v[k]:.3f}" for k, _ in OBJECTIVES))
        elif a.command == "tune":
            study = tune(parse_space(a.param), n_trials=a.n_trials, users=a.users, first_user=a.first_user,
                         trials=a.trials, seed=a.seed, config=a.config, model=model, plant=a.plant, block=a.block,
                         storage=a.storage, study_name=a.study_name, sampler_seed=a.sampler_seed,
                         parallel=a.parallel, out=a.out, progress=not a.quiet, validate_users=a.validate_users,
                         validate_seeds=[int(s) for s in _split_values(a.validate_seeds)],
                         validate_first_user=a.validate_first_user, validate_plant=a.validate_plant,
                         **_runner_args(a))
            _print_tune(study, a.out)
        else:
            effects = sensitivity(parse_space(a.param, SENSITIVITY_SPACE), users=a.users, first_user=a.first_user, trials=a.trials,
                                  seed=a.seed, config=a.config, model=model, plant=a.plant, block=a.block,
                                  out=a.out, progress=not a.quiet, **_runner_args(a))
            for e in effects:
                print(f"{e['parameter']:28s} {e['end']:4s} {_text(e['value']):>6s} {e['metric']:16s} "
                      f"{e['change']:+9.3f} +- {e['change_ci95']:.3f} ({e['change_pct']:+.1f} %)")
    except StudyError as e:
        print(f"sharc.study: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sharc.study: interrupted; finished tasks are kept in {os.path.join(a.out, 'tasks')}: run the same "
              "command again to resume", file=sys.stderr)
        return 130
    return 0


def _print_tune(study, out):
    front = pareto_front(study)
    print(f"{len(front)} configurations on the Pareto front (of {len(study.trials)} trials): "
          f"{os.path.join(out, 'pareto.csv')}, {os.path.join(out, 'pareto.png')}")
    for t in front:
        print(f"  trial {t.number:3d}: force {t.values[0]:.3f} N, fight {t.values[1]:.3f} s, "
              f"completion {t.values[2]:.3f} s  " + ", ".join(f"{k}={v:.4g}" for k, v in t.params.items()))
    path = os.path.join(out, "validation.json")
    if os.path.exists(path):
        with open(path) as f:
            v = json.load(f)
        if v.get("chosen_trial") is None:
            print("validation: " + v.get("note", "nothing to validate"))
            return
        print(f"validation on users {v['first_user']}-{v['first_user'] + v['users'] - 1}, seeds "
              f"{','.join(map(str, v['seeds']))} (never seen by the study), plant {v.get('plant')}: trial "
              f"{v['chosen_trial']} vs the default (means over users; +- the seed-to-seed std)")
        for name in ("default", "chosen"):
            e = v[name]
            tun = e.get("tuning") or {}
            print(f"  {name:8s} " + "; ".join(
                f"{k} tuning {tun.get(k, float('nan')):.3f}, unseen {e[k]['mean']:.3f} +- {e[k]['seed_std']:.3f}"
                for k, _ in OBJECTIVES) + f"; passive force {e['passive']['force_mean']:.3f}")
        print("  chosen beats the default on force and fight time beyond the seed-to-seed spread: "
              f"{'yes' if v['beats_default'] else 'no'}")


def _sigint_as_keyboard_interrupt():
    # A study run in the background (nohup, &) may have SIGINT ignored; Ctrl-C and `kill -INT` must stop it.
    if signal.getsignal(signal.SIGINT) in (signal.SIG_IGN, None):
        signal.signal(signal.SIGINT, signal.default_int_handler)


if __name__ == "__main__":
    # Run as sharc.study (not __main__), so the workers unpickle the tasks' functions by that name.
    import sharc.study as _study
    _study._sigint_as_keyboard_interrupt()
    sys.exit(_study.main())
