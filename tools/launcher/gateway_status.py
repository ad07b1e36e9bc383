"""The gateway's machine-readable status channel (flotilla-gateway --status-out PATH): JSON lines,
one object per line, flushed about once a second and at each mission-state change:

    {"t_monotonic_s": <CLOCK_MONOTONIC s>, "state": "starting"|"waiting"|"running"|"stopped"|"done",
     "mission_time_s": <s or null>, "duration_s": ..., "vessels_heard": n, "vessels_lost": n, ...}

A restarted gateway (--rejoin) appends to the same file. StatusTail reads what was appended since
its last call, without blocking and keeping a partial last line for later; MissionClock turns the
records into the mission's start on this machine's CLOCK_MONOTONIC (Python's time.monotonic()):
mission start = t_monotonic_s - mission_time_s.
"""

import json
import math
import os
import time

READ_CHUNK = 1 << 16


class StatusTail:
    """The records appended to a JSON-lines file since the last read(). A missing file is no
    record yet; a line not yet ended by a newline waits for the rest; a line that is not a JSON
    object is counted in bad_lines and skipped. A file replaced (another inode) or truncated
    (shorter than what was read) is read again from its start."""

    def __init__(self, path):
        self.path = path
        self.bad_lines = 0
        self._inode = None
        self._offset = 0
        self._partial = b""

    def _read_new_bytes(self):
        try:
            fd = os.open(self.path, os.O_RDONLY | os.O_NONBLOCK)
        except FileNotFoundError:
            return b""
        try:
            st = os.fstat(fd)
            if st.st_ino != self._inode or st.st_size < self._offset:
                self._inode, self._offset, self._partial = st.st_ino, 0, b""
            os.lseek(fd, self._offset, os.SEEK_SET)
            chunks = []
            while True:
                chunk = os.read(fd, READ_CHUNK)
                if not chunk:
                    break
                chunks.append(chunk)
        finally:
            os.close(fd)
        data = b"".join(chunks)
        self._offset += len(data)
        return data

    def read(self):
        """The complete records (dicts) appended since the last call, in file order."""
        lines = (self._partial + self._read_new_bytes()).split(b"\n")
        self._partial = lines.pop()  # b"" after a final newline, else the partial last line
        records = []
        for line in lines:
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except ValueError:
                record = None
            if isinstance(record, dict):
                records.append(record)
            else:
                self.bad_lines += 1
        return records


def _finite_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def mission_start(record):
    """The mission's start on CLOCK_MONOTONIC that one record gives, None if it gives none (no
    mission time yet: starting, waiting)."""
    t, mission_t = record.get("t_monotonic_s"), record.get("mission_time_s")
    if not _finite_number(t) or not _finite_number(mission_t):
        return None
    return float(t) - float(mission_t)


class MissionClock:
    """Mission time on this machine's CLOCK_MONOTONIC, from the gateway's status records. The
    earliest start any record gives is kept: a mission time that stood still for a while (a
    frozen plant, a gateway restarting) only makes a later estimate."""

    def __init__(self, path):
        self.tail = StatusTail(path)
        self.mission_t0 = None   # the mission's start on CLOCK_MONOTONIC, None before it runs
        self.state = None        # the last record's state
        self.last = None         # the last record

    def update(self):
        """Read what the gateway appended; returns the records read."""
        records = self.tail.read()
        for record in records:
            self.last = record
            self.state = record.get("state", self.state)
            t0 = mission_start(record)
            if t0 is not None:
                self.mission_t0 = t0 if self.mission_t0 is None else min(self.mission_t0, t0)
        return records

    def mission_time(self, now=None):
        """Mission time now (time.monotonic() if now is None), None before the mission started."""
        if self.mission_t0 is None:
            return None
        return (time.monotonic() if now is None else now) - self.mission_t0
