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
``bag_repair``: rebuild a complete bag from the MCAP file a killed recorder left behind.

:usage: ``bag_repair BAG_DIR``

A recorder killed (SIGKILL, a crash) or stopped by a write error leaves ``<dir>/<name>_0.mcap``
without summary and index, and no ``metadata.yaml``. The records of such a file are still readable
from its start: mcap's non-seeking StreamReader reads them, checking each chunk's CRC, until
the first incomplete one. They are copied into a new file with
:class:`.writer.BagWriter`: the same schemas, channels (metadata byte for byte, so
the offered QoS strings rosbags compares stay identical) and messages (times, sequence numbers,
bytes), then the summary, index and ``metadata.yaml`` a finished recording has. The damaged
original is kept as ``<name>_0.mcap.damaged``; the counts of recovered messages per topic are
printed.

Exit status 0 after a repair and for a complete bag (left untouched), 1 when the directory
holds no ``<name>_0.mcap``, a ``.damaged`` file from an earlier repair is in the way, or the
files cannot be read or written (the original is then left as it was).
"""

import argparse
import os
import shutil
import struct
import sys
import tempfile

from mcap.exceptions import EndOfFile
from mcap.exceptions import McapError
from mcap.records import Channel
from mcap.records import Message
from mcap.records import Schema
from mcap.stream_reader import StreamReader
from mcap.writer import MCAP0_MAGIC

from .writer import BagWriter

#: Suffix of the damaged original, kept next to the rebuilt file.
DAMAGED_SUFFIX = '.damaged'

_METADATA_FILE = 'metadata.yaml'


def _is_complete(path, mcap_path):
    """Tell whether a bag has metadata.yaml and an MCAP file that ends with footer and magic."""
    if not os.path.isfile(os.path.join(path, _METADATA_FILE)):
        return False
    with open(mcap_path, 'rb') as stream:
        size = stream.seek(0, os.SEEK_END)
        stream.seek(max(size - len(MCAP0_MAGIC), 0))
        return size > 2 * len(MCAP0_MAGIC) and stream.read() == MCAP0_MAGIC


def recover(mcap_path, writer):
    """
    Copy the records of a possibly truncated MCAP file into a bag, up to the first bad one.

    :param mcap_path: The (damaged) rosbag2 MCAP file.
    :param writer: An open planar2dof_sim.bag.writer.BagWriter; every channel becomes a topic.

    :returns: ({topic: messages copied}, why reading stopped: None after the footer).
    """
    schemas = {}
    topics = {}  # channel id in the damaged file: topic name
    counts = {}
    with open(mcap_path, 'rb') as stream:
        records = StreamReader(stream, validate_crcs=True).records
        while True:
            try:
                record = next(records)
            except StopIteration:
                return counts, None
            except (EndOfFile, struct.error):
                return counts, 'the file ends without its summary'
            except (McapError, ValueError) as error:  # a bad CRC is a ValueError
                return counts, str(error)
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel) and record.id not in topics:
                # The summary section repeats the channels: the first copy is the one.
                writer.copy_topic(schemas[record.schema_id], record)
                topics[record.id] = record.topic
                counts[record.topic] = 0
            elif isinstance(record, Message):
                topic = topics[record.channel_id]
                writer.write(topic, record.data, record.log_time, record.publish_time,
                             record.sequence)
                counts[topic] += 1


def main(argv=None):
    """Repair the bag named on the command line; return the exit status."""
    parser = argparse.ArgumentParser(prog='bag_repair', description=__doc__.split('\n')[1])
    parser.add_argument('bag', metavar='BAG_DIR', help='bag directory (rosbag2 layout)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    path = os.path.abspath(args.bag)
    name = os.path.basename(path)
    file_name = f'{name}_0.mcap'
    mcap_path = os.path.join(path, file_name)
    damaged = mcap_path + DAMAGED_SUFFIX
    if not os.path.isfile(mcap_path):
        print(f'bag_repair: {path} holds no MCAP file {file_name}: not a bag directory, or '
              'not one of a recorder', file=sys.stderr)
        return 1
    if _is_complete(path, mcap_path):
        print(f'bag_repair: {path} is complete; nothing to repair')
        return 0
    if os.path.lexists(damaged):
        print(f'bag_repair: {damaged} is in the way (from an earlier repair?); move it '
              'elsewhere first', file=sys.stderr)
        return 1
    # Built next to the original (one file system, so the moves below are renames), in a
    # directory named like the bag: BagWriter names the file after it.
    try:
        scratch = tempfile.mkdtemp(prefix='.bag_repair-', dir=path)
        try:
            with BagWriter(os.path.join(scratch, name)) as writer:
                counts, stopped = recover(mcap_path, writer)
            os.replace(mcap_path, damaged)
            for rebuilt in (file_name, _METADATA_FILE):
                os.replace(os.path.join(scratch, name, rebuilt), os.path.join(path, rebuilt))
        finally:
            shutil.rmtree(scratch)
    except OSError as error:  # BagWriteError too: e.g. the disk is still full
        print(f'bag_repair: {error}; {mcap_path} is left as it was', file=sys.stderr)
        return 1
    print(f'bag_repair: read {file_name} up to '
          + (f'its last complete record ({stopped})' if stopped else 'its end'))
    print(f'bag_repair: kept the damaged original as {damaged}')
    listing = ', '.join(f'{topic}: {count}' for topic, count in counts.items())
    print(f'bag_repair: recovered {sum(counts.values())} messages: {{{listing}}} into {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
