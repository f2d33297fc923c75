# Copyright 2026 The planar2dof_sim Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Start-up time and per-task overhead of a distributed engine: Dask distributed or Ray.

:usage: ``python -m bench.engine_overhead [--engine dask|ray] [--workers N] [--tasks N]``

Needs only the engine (no planar2dof_sim import), so the same script measures Ray in a venv
of its own (Ray is not a dependency of the project). On one machine, loopback only:

- start-up: from nothing to a cluster of ``--workers`` single-threaded worker processes that
  has returned one task's result [s] (Dask: ``LocalCluster`` + ``Client``; Ray:
  ``ray.init``); shut-down: from the last result to the cluster stopped [s]; the medians of
  ``--repeats`` are printed beside each run;
- overhead per task, batched: ``--tasks`` empty tasks submitted at once, all results
  gathered; wall time / tasks [ms] (what a sweep of many short samples pays per sample);
- round trip: one empty task submitted and its result awaited, one after the other; the
  median [ms] (what a tuner that waits on each batch pays).
"""

import argparse
import logging
import statistics
import time


def noop(index):
    """Return the index: an empty task."""
    return index


def _dask(workers, tasks, round_trips):
    from distributed import Client, LocalCluster
    start = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      host='127.0.0.1', dashboard_address='127.0.0.1:0',
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        client.submit(noop, -1).result()
        started = time.perf_counter() - start
        begin = time.perf_counter()
        assert client.gather(client.map(noop, range(tasks), pure=False)) == list(range(tasks))
        batched = (time.perf_counter() - begin) / tasks
        trips = []
        for i in range(round_trips):
            begin = time.perf_counter()
            client.submit(noop, i, pure=False).result()
            trips.append(time.perf_counter() - begin)
        begin = time.perf_counter()
    return started, batched, statistics.median(trips), time.perf_counter() - begin


def _ray(workers, tasks, round_trips):
    import ray
    start = time.perf_counter()
    ray.init(num_cpus=workers, include_dashboard=False, logging_level=logging.ERROR,
             _node_ip_address='127.0.0.1')
    try:
        remote = ray.remote(num_cpus=1)(noop)
        ray.get(remote.remote(-1))
        started = time.perf_counter() - start
        begin = time.perf_counter()
        assert ray.get([remote.remote(i) for i in range(tasks)]) == list(range(tasks))
        batched = (time.perf_counter() - begin) / tasks
        trips = []
        for i in range(round_trips):
            begin = time.perf_counter()
            ray.get(remote.remote(i))
            trips.append(time.perf_counter() - begin)
    finally:
        begin = time.perf_counter()
        ray.shutdown()
    return started, batched, statistics.median(trips), time.perf_counter() - begin


ENGINES = {'dask': _dask, 'ray': _ray}


def measure(engine='dask', workers=2, tasks=1000, round_trips=100, repeats=3):
    """
    Return {'startup': [s], 'shutdown': [s], 'batched_ms': …, 'round_trip_ms': …}.

    The per-task figures are the medians over the repeats.
    """
    runs = [ENGINES[engine](workers, tasks, round_trips) for _ in range(repeats)]
    return {'startup': [run[0] for run in runs], 'shutdown': [run[3] for run in runs],
            'batched_ms': statistics.median(run[1] for run in runs) * 1e3,
            'round_trip_ms': statistics.median(run[2] for run in runs) * 1e3}


def describe(engine, figures, workers):
    """Return the figures as one line."""
    startup, shutdown = figures['startup'], figures['shutdown']
    return (f'{engine}, {workers} workers: start-up {statistics.median(startup):.2f} s (runs '
            + ', '.join(f'{s:.2f}' for s in startup) + f'), shut-down '
            f'{statistics.median(shutdown):.2f} s (runs ' + ', '.join(
                f'{s:.2f}' for s in shutdown) + f'), {figures["batched_ms"]:.2f} ms per task '
            f'batched, {figures["round_trip_ms"]:.2f} ms per round trip')


def main():
    """Print the engine's start-up and per-task overhead."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--engine', choices=sorted(ENGINES), default='dask')
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--tasks', type=int, default=1000)
    parser.add_argument('--repeats', type=int, default=3)
    args = parser.parse_args()
    figures = measure(args.engine, args.workers, args.tasks, repeats=args.repeats)
    print(describe(args.engine, figures, args.workers))


if __name__ == '__main__':
    main()
