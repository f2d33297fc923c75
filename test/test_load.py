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
Load: the full node set at 1 kHz for 60 s of sim time, every topic recorded.

Domain 127 belongs to this file. The slowest test: the recorded node set runs at a real-time
factor of about 0.8 on 2 cores, so 60 s of sim time take a minute or two of wall time.
"""

import re
import threading
import time

from harness.node_set import joint_states, published_and_recorded, run_node_set
from planar2dof_sim.bag.writer import bag_message_counts

LOAD_DURATION = 60.0  # [s] of sim time


def resident_kib(pid):
    """Return the resident set size of a process [KiB], or None once it is gone."""
    try:
        with open(f'/proc/{pid}/status', encoding='ascii') as stream:
            match = re.search(r'VmRSS:\s+(\d+) kB', stream.read())
    except OSError:
        return None
    return int(match.group(1)) if match else None


def test_sixty_seconds_at_one_kilohertz_lose_nothing(tmp_path, reliability):
    """Prove every published message is in the bag and the recorder's memory stays flat."""
    samples = []

    def watch_recorder(processes, _common, _env, _logs):
        def sample():
            while (rss := resident_kib(processes['recorder'].pid)) is not None:
                samples.append((time.monotonic(), rss))
                time.sleep(1.0)
        threading.Thread(target=sample, daemon=True).start()

    # 60 s of sim time, with room for a real-time factor down to 0.1 on a loaded machine
    bag, codes, logs = run_node_set(tmp_path, 127, ['-p', f'run_duration:={LOAD_DURATION}'],
                                    watch_recorder, timeout=LOAD_DURATION / 0.1)
    assert all(code == 0 for code in codes.values()), codes
    counts = bag_message_counts(bag)
    # Every step is in the bag; a step the plant had to re-send (no answer within 0.25 s)
    # counts twice in what it published, and the bag must hold those copies too.
    steps = round(LOAD_DURATION / 1e-3) + 1
    assert sorted(joint_states(bag)) == list(range(steps))
    pairs = published_and_recorded(bag)
    assert pairs['/joint_states'][0] >= steps
    short = {topic: pair for topic, pair in pairs.items() if pair[0] != pair[1]}
    assert not short, f'(published, recorded) differ: {short}'
    # Memory: after the first tenth of the run the recorder's RSS may not keep growing.
    assert len(samples) > 10
    warm = samples[len(samples) // 10][1]
    peak = max(rss for _t, rss in samples)
    assert peak - warm < 30 * 1024, f'recorder RSS grew {peak - warm} KiB after warm-up'
    total = sum(counts.values())
    reliability('load: 60 s of sim time at 1 kHz, every topic recorded',
                f'{total} messages on {len(counts)} topics',
                'bag counts equal the counts the publishers report; recorder RSS '
                f'{warm // 1024} MiB after warm-up, peak {peak // 1024} MiB', '0')
