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
A study's table on disk, written as rows finish, read back to resume.

Layout of the output folder::

    rows/part-<first sample>-<rows>.parquet   rows as they finished, one part per flush
    results.parquet (or results.csv)          every row once, sorted by sample

A part is written to a temporary name and renamed, so a killed sweep leaves only whole
parts; rerunning reads them, skips their samples, and writes no row twice (rows are keyed by
their sample index: a second result for an index, from a retried task, is dropped). Every
file carries the spec (compact JSON) and the package version in its metadata
(``planar2dof_sim.spec``, ``planar2dof_sim.version``; CSV: ``#`` lines before the header),
and a folder holding another spec's rows is refused.
"""

import os
from pathlib import Path
import time
import xml.etree.ElementTree as ElementTree

import numpy as np
import pyarrow as pa
import pyarrow.csv
import pyarrow.parquet as pq

from . import columns

SPEC_KEY = b'planar2dof_sim.spec'
VERSION_KEY = b'planar2dof_sim.version'
#: A part is written once this many rows wait, or FLUSH_SECONDS after the last part.
FLUSH_ROWS = 50
FLUSH_SECONDS = 2.0


class StoreError(RuntimeError):
    """The output folder holds rows of another spec."""


def package_version():
    """Return the package version of package.xml (source tree, else the installed share)."""
    source = Path(__file__).resolve().parents[2] / 'package.xml'
    if not source.exists():
        from ament_index_python.packages import get_package_share_directory
        source = Path(get_package_share_directory('planar2dof_sim')) / 'package.xml'
    return ElementTree.parse(source).getroot().findtext('version')


def _axis_type(axis):
    values = axis.values or (0.0,)
    if isinstance(values[0], bool):
        return pa.bool_()
    if isinstance(values[0], str):
        return pa.string()
    return pa.int64() if isinstance(values[0], int) else pa.float64()


def table_schema(spec):
    """Return the Arrow schema of a spec's rows (sample, swept keys, options, metrics)."""
    fields = [(columns.SAMPLE, pa.int64())] + [(a.key, _axis_type(a)) for a in spec.axes]
    fields += [('command_delay', pa.int64()), ('integrator', pa.string())]
    for name in columns.metric_names(len(spec.base['link.mass'])):
        kind = {'stable': pa.bool_(), 'failure': pa.string()}.get(name, pa.float64())
        fields.append((name, kind))
    return pa.schema(fields, metadata={SPEC_KEY: spec.text.encode(),
                                       VERSION_KEY: package_version().encode()})


class ResultStore:
    """
    The rows of one study in one folder.

    :ivar done: the sample indices whose rows are on disk or waiting to be written
    """

    def __init__(self, folder, spec):
        """
        Open (or create) the folder; read the rows a previous run left.

        :raises StoreError: when its rows belong to another spec
        """
        self.folder = Path(folder)
        self.parts = self.folder / 'rows'
        self.parts.mkdir(parents=True, exist_ok=True)
        self.schema = table_schema(spec)
        self.spec_text = spec.text
        self.pending = []
        self.last_flush = time.monotonic()
        self.done = set(self._read_parts()[columns.SAMPLE].to_pylist())

    def _read_parts(self):
        tables = []
        for path in sorted(self.parts.glob('part-*.parquet')):
            table = pq.read_table(path)
            if (table.schema.metadata or {}).get(SPEC_KEY, b'').decode() != self.spec_text:
                raise StoreError(f'{self.folder} holds the rows of another spec ({path.name}); '
                                 'give another --out or remove it')
            tables.append(table.cast(self.schema))
        return pa.concat_tables(tables) if tables else self.schema.empty_table()

    def add(self, row):
        """Queue a finished row; return False (and drop it) if its sample is already in."""
        if row[columns.SAMPLE] in self.done:
            return False
        self.done.add(row[columns.SAMPLE])
        self.pending.append(row)
        if len(self.pending) >= FLUSH_ROWS or time.monotonic() - self.last_flush >= FLUSH_SECONDS:
            self.flush()
        return True

    def flush(self):
        """Write the queued rows as one part (temporary name, then renamed)."""
        self.last_flush = time.monotonic()
        if not self.pending:
            return
        table = pa.Table.from_pylist(self.pending, schema=self.schema)
        first = min(row[columns.SAMPLE] for row in self.pending)
        path = self.parts / f'part-{first:07d}-{len(self.pending)}-{os.getpid()}.parquet'
        temporary = path.with_suffix('.tmp')
        pq.write_table(table, temporary)
        os.replace(temporary, path)
        self.pending = []

    def table(self):
        """Return every row on disk once (the first of an index), sorted by sample."""
        self.flush()
        table = self._read_parts()
        samples = table[columns.SAMPLE].to_numpy()
        _, first = np.unique(samples, return_index=True)
        return table.take(first)

    def write_results(self, csv=False):
        """Write results.parquet (or results.csv with ``#`` metadata lines); return its path."""
        table = self.table()
        if not csv:
            path = self.folder / 'results.parquet'
            pq.write_table(table, path)
            return path
        path = self.folder / 'results.csv'
        metadata = self.schema.metadata
        with open(path, 'wb') as stream:
            stream.write(b'# planar2dof_sim.version: ' + metadata[VERSION_KEY] + b'\n')
            stream.write(b'# planar2dof_sim.spec: ' + metadata[SPEC_KEY] + b'\n')
            pyarrow.csv.write_csv(table, stream)
        return path
