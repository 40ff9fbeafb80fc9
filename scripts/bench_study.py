#!/usr/bin/python3
"""Throughput of sharc.study: the same sweep on a LocalCluster of one single-threaded worker and on one of
two, alternated round by round in one session; the median of the per-round ratios (docs/PERFORMANCE.md).

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_study.py [--rounds 3] [--users 6] [--plant mujoco]
                                                                     [--cluster process|local] [--nice 10]

--cluster process (default): `dask scheduler` and `dask worker` processes connected by address, each in
its own session, as on separate machines (sharc.study.ProcessCluster). --cluster local: LocalCluster,
whose workers share this session; with the kernel's autogroup scheduling (Linux's default on desktops and
this machine) a session gets one share of the CPUs however many processes it runs, so on a loaded
machine its workers split one share. Both clusters are started before the first round, so their
start-up is not timed; no journal is kept, so every round computes every task. Each round also checks
that both tables are the same bit for bit.
"""
import argparse
import logging
import statistics
import sys
import time

import sharc.study as st


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--users", type=int, default=6)
    ap.add_argument("--plant", default="mujoco", choices=["mujoco", "ideal"])
    ap.add_argument("--cluster", default="process", choices=["process", "local"])
    ap.add_argument("--nice", type=int, default=10, help="priority of the process cluster's sessions (default 10)")
    args = ap.parse_args()
    import tempfile

    from distributed import Client, LocalCluster

    grid = st.grid({"shared.yield_onset": [6.0, 12.0], "motion.omega": [1.5, 2.5]})
    clients, clusters = {}, []
    tmp = tempfile.mkdtemp(prefix="sharc_bench_study_")
    for n in (1, 2):
        if args.cluster == "local":
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=logging.ERROR)
            clients[n] = Client(cluster)
        else:
            cluster = st.ProcessCluster(n, f"{tmp}/{n}", nice=args.nice)
            clients[n] = cluster.client()
        clusters.append(cluster)
    run = dict(users=args.users, trials=1, plant=args.plant, block=1, progress=False)
    # One untimed sweep each: the workers import sharc and load the model once.
    reference = st.sweep(grid, client=clients[1], **dict(run, users=1)).to_csv()
    assert st.sweep(grid, client=clients[2], **dict(run, users=1)).to_csv() == reference
    times = {1: [], 2: []}
    tables = set()
    for r in range(args.rounds):
        for n in ((1, 2) if r % 2 == 0 else (2, 1)):
            t0 = time.perf_counter()
            tables.add(st.sweep(grid, client=clients[n], **run).to_csv())
            times[n].append(time.perf_counter() - t0)
            print(f"round {r + 1}: {n} worker(s) {times[n][-1]:.2f} s", flush=True)
    ratios = [a / b for a, b in zip(times[1], times[2])]
    tasks = len(grid) * args.users + args.users  # shared blocks of one user, and the shared passive runs
    print(f"{len(grid)} configurations x {args.users} users x 1 trial ({args.plant}), {tasks} tasks of one user, "
          f"{args.cluster} cluster:")
    print(f"  1 worker : median {statistics.median(times[1]):.2f} s")
    print(f"  2 workers: median {statistics.median(times[2]):.2f} s")
    print(f"  speed-up 2 vs 1 (median of per-round ratios): {statistics.median(ratios):.2f}x "
          f"(rounds: {', '.join(f'{x:.2f}' for x in ratios)})")
    print(f"  tables identical across rounds and worker counts: {len(tables) == 1}")
    for c in clients.values():
        c.close()
    for cluster in clusters:
        cluster.close()
    return 0 if len(tables) == 1 else 1


if __name__ == "__main__":
    sys.exit(main())
