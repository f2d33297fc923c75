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
A child process whose merged output a thread reads line by line, for the tests and benches.

A child that writes into a pipe nobody reads blocks once the pipe is full, and readline()
on a pipe cannot time out; so a thread drains the child's stdout (stderr merged into it)
from the start into :attr:`LineProcess.lines` (the output so far, for error messages) and a
queue (the lines not yet waited for), and :meth:`LineProcess.wait_for` takes lines off the
queue until one holds the text or the time is up. The process is always reaped:
:meth:`~LineProcess.stop` signals it until it exits, :meth:`~LineProcess.close` waits for
it and the last line.
"""

import queue
import signal
import subprocess
import threading
import time


class LineNotSeen(RuntimeError):
    """The child exited, or the time ran out, before it wrote the line waited for."""


class LineProcess:
    """A child process, its stdout and stderr read line by line by a thread."""

    def __init__(self, command, env, cwd=None):
        """
        Start ``command`` with stdin from /dev/null and its output read from now on.

        :param env: the child's environment; :param cwd: its working directory
        """
        self.process = subprocess.Popen(command, env=env, cwd=cwd, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                        text=True)
        self.lines = []
        #: Whether :meth:`stop` ever had to SIGKILL it (Fast DDS leaves its files then).
        self.killed = False
        self._queue = queue.Queue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.process.stdout:
            self.lines.append(line.rstrip('\n'))
            self._queue.put(line.rstrip('\n'))
        self._queue.put(None)

    @property
    def output(self):
        """Return everything the child wrote so far, stdout and stderr merged."""
        return '\n'.join(self.lines)

    def wait_for(self, text, timeout):
        """
        Return the next line that holds ``text``; the lines before it are passed over.

        :raises LineNotSeen: the output ended, or ``timeout`` [s] passed, first (the
            message holds the output so far)
        """
        deadline = time.monotonic() + timeout
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise LineNotSeen(f'no {text!r} within {timeout} s; output:\n{self.output}')
            try:
                line = self._queue.get(timeout=remaining)
            except queue.Empty:
                continue
            if line is None:
                self._queue.put(None)  # the end, for the next wait too
                raise LineNotSeen(f'exited ({self.process.wait()}) before {text!r}; '
                                  f'output:\n{self.output}')
            if text in line:
                return line

    def close(self, timeout):
        """Wait for the exit and, up to ``timeout`` [s], the last line; return the status."""
        status = self.process.wait()
        self._reader.join(timeout)
        self.process.stdout.close()
        return status

    def stop(self, timeout):
        """
        Stop the child with SIGINT, then SIGTERM, then SIGKILL, then close; return the status.

        Each signal gets ``timeout`` [s]; SIGCONT goes first, since a stopped process would
        not exit. A child that has exited already is only closed.
        """
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if self.process.poll() is not None:
                break
            self.killed = self.killed or sig == signal.SIGKILL
            self.process.send_signal(signal.SIGCONT)
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                continue
        return self.close(timeout)

    def finish(self, timeout, stop_timeout):
        """Wait ``timeout`` [s] for the exit, then :meth:`stop`; return the exit status."""
        try:
            self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            pass
        return self.stop(stop_timeout)
