"""Sweep throughput on 1 and 2 Dask workers (LocalCluster on this machine).

    .venv/bin/python bench/sweep_scaling.py

For each quantity: the throughput of `wheelshimmy.sweep.sweep` (points per
second of the sweep call, best of 3) on warm workers, each having computed
one small chunk first (`Client.run`), so that numba's compilation or cache
loading is not in it; the points per CPU-second the workers used (what the
throughput would be per free core); and the cold cost per worker (start,
import, compile) as the time of that first chunk.  Prints a Markdown table
and the load average (the machine may be shared).
"""
import logging
import math
import os
import time

import numpy as np
import psutil
from distributed import Client, LocalCluster

from wheelshimmy.sweep import compute_chunk, define, sweep

REPEAT = 3
"""Timed sweeps per row; the table gives the fastest (the machine may be shared)."""

CASES = {
    "shimmy": ({"C_D": np.linspace(0.0, 50.0, 8), "V0": np.linspace(50.0, 3000.0, 2000),
                "T": np.linspace(0.0, 8.0, 250)}, {}),
    "floquet": ({"delta_N": [300.0], "omega": np.linspace(40.0, 160.0, 16),
                 "T": np.linspace(0.0, 8.0, 16), "V0": np.linspace(300.0, 3000.0, 16)},
                {"chunk_points": 512}),
}


def warm(quantity):
    """One small chunk of ``quantity`` in this worker: its wall time (s)."""
    axes, _ = CASES[quantity]
    small = {name: np.atleast_1d(values)[:2] for name, values in axes.items()}
    began = time.perf_counter()
    compute_chunk(define(quantity, small), 0, 1)
    return time.perf_counter() - began


def worker_memory():
    """Resident memory of this worker process (MiB)."""
    return psutil.Process().memory_info().rss / 2**20


def worker_cpu():
    """CPU time of this worker process so far (s)."""
    times = psutil.Process().cpu_times()
    return times.user + times.system


def main():
    rows = []
    for workers in (1, 2):
        began = time.perf_counter()
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          host="127.0.0.1", dashboard_address=None,
                          silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            start = time.perf_counter() - began
            for quantity, (axes, options) in CASES.items():
                first = max(client.run(warm, quantity).values())
                size = int(np.prod([np.size(v) for v in axes.values()]))
                seconds, cpu = math.inf, math.inf
                for _ in range(REPEAT):
                    before = sum(client.run(worker_cpu).values())
                    t = time.perf_counter()
                    sweep(quantity, axes, executor=client, **options)
                    seconds = min(seconds, time.perf_counter() - t)
                    cpu = min(cpu, sum(client.run(worker_cpu).values()) - before)
                memory = max(client.run(worker_memory).values())
                rows.append((quantity, workers, size, seconds, size / seconds, size / cpu, start,
                             first, memory))
    print("| quantity | workers | points | sweep (s) | points/s | points per worker CPU-s "
          "| cluster start (s) | first chunk per worker (s) | worker RSS (MiB) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for quantity, workers, size, seconds, rate, per_cpu, start, first, memory in rows:
        print(f"| {quantity} | {workers} | {size} | {seconds:.2f} | {rate:.3g} | {per_cpu:.3g} "
              f"| {start:.1f} | {first:.1f} | {memory:.0f} |")
    print(f"\nload average after the run: {os.getloadavg()}, cores: {os.cpu_count()}")


if __name__ == "__main__":
    main()
