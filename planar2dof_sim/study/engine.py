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
The engine every study runs on: Dask distributed, on a local cluster or an existing one.

With no address (neither ``--address`` nor Dask's ``DASK_SCHEDULER_ADDRESS``) it starts a
``distributed.LocalCluster`` of one single-threaded worker process per core, scheduler
and workers on 127.0.0.1 only, the scheduler's HTTP routes on a free port of 127.0.0.1
(:data:`HTTP_ADDRESS`; no dashboard, bokeh is not installed); with one it connects to
that scheduler and changes nothing there (its workers need planar2dof_sim importable).
Tasks are submitted with ``retries`` (a task that raises is run again) and a key of their
own: a task lost with a killed worker is rescheduled by the scheduler, and results come
back as they finish.
"""

from contextlib import contextmanager
import logging
import os

import dask
from distributed import as_completed, Client, LocalCluster

#: Times a failing task is run again (``Client.submit(retries=…)``).
RETRIES = 3
#: The local scheduler's HTTP server (health, metrics): loopback, a free port (a second
#: cluster on the machine would otherwise meet the first one's 8787 and warn).
HTTP_ADDRESS = '127.0.0.1:0'


def add_arguments(parser):
    """Add the engine's command-line options (``--address``, ``--workers``) to a parser."""
    parser.add_argument('--address', metavar='ADDR',
                        help='Dask scheduler to use (default: DASK_SCHEDULER_ADDRESS, else a '
                             'local cluster)')
    parser.add_argument('--workers', type=int, metavar='N',
                        help='local cluster worker processes (default: one per core)')


def scheduler_address(address=None):
    """Return the scheduler to use: ``address``, else Dask's configured one, else None."""
    return address or dask.config.get('scheduler-address', None)


@contextmanager
def connect(address=None, workers=None):
    """
    Yield a ``distributed.Client``: to ``address`` (or Dask's configured one), else local.

    :param address: scheduler address, e.g. ``tcp://10.0.0.5:8786`` (None: see above)
    :param workers: worker processes of the local cluster (None: one per core); ignored
        with an address
    """
    address = scheduler_address(address)
    if address:
        with Client(address) as client:
            yield client
        return
    with LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1,
                      processes=True, host='127.0.0.1', dashboard_address=HTTP_ADDRESS,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


def describe(client):
    """Return one line naming the scheduler and its workers, e.g. for the sweep's log."""
    info = client.scheduler_info()
    threads = sum(w['nthreads'] for w in info['workers'].values())
    return f'Dask scheduler {info["address"]}: {len(info["workers"])} workers, {threads} threads'


def run_all(client, function, items, keys, retries=RETRIES):
    """
    Run ``function(item)`` for every item on the cluster; yield the results as they finish.

    :param keys: one task key per item (unique in the cluster, e.g. ``sweep-<hash>-17``)
    :param retries: times a task that raised is run again before its error is raised here
    """
    futures = [client.submit(function, item, key=key, retries=retries, pure=False)
               for item, key in zip(items, keys)]
    for future in as_completed(futures):
        result = future.result()
        future.release()
        yield result
