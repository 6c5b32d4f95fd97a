"""
Durable learning: an append-only journal of presentations plus snapshots.

The learner appends every presentation it takes to the journal (one JSON line,
fsynced) before it learns it, and now and then writes a snapshot of its state (the
estimator without its history, what was seen per source, and the journal's length
at that moment), atomically. On start it loads the snapshot and replays the journal
after it, so the cost of persistence does not grow with the history, and after a
crash at any moment no presentation that was learned is lost: replaying the journal
from the start (``bumper-mdp learn``) gives the same estimates.
"""

import bisect
from dataclasses import dataclass, field
import json
import os
from typing import Any, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple

from bumper_mdp.io.errors import InputError, printable
from bumper_mdp.io.presentations import MAX_INDEX


def journal_path(checkpoint: str) -> str:
    """Return the journal beside a snapshot: ``x.json`` -> ``x.journal.jsonl``."""
    base = checkpoint[:-5] if checkpoint.endswith('.json') else checkpoint
    return base + '.journal.jsonl'


@dataclass
class SeenIndices:
    """
    The indices taken from one source, as sorted disjoint ``[first, last]`` runs.

    Out-of-order arrivals fill gaps; a repeat is recognised however old it is; the
    size is the number of gaps, not of presentations.
    """

    runs: List[List[int]] = field(default_factory=list)

    @classmethod
    def from_runs(cls, runs: Iterable[Sequence[Any]], name: str) -> 'SeenIndices':
        """Rebuild saved runs; InputError ``name`` unless sorted, disjoint, in 0..2**53."""
        out, last = cls(), -1
        for a, b in runs:
            a, b = int(a), int(b)
            if not last < a <= b <= MAX_INDEX:
                raise InputError(name, [a, b], 'must be sorted disjoint runs of indices')
            out.runs.append([a, b])
            last = b
        return out

    @property
    def count(self) -> int:
        """How many indices were taken."""
        return sum(b - a + 1 for a, b in self.runs)

    def __contains__(self, index: object) -> bool:
        if not isinstance(index, int):
            return False
        i = bisect.bisect_right(self.runs, [index, MAX_INDEX + 1]) - 1
        return i >= 0 and self.runs[i][0] <= index <= self.runs[i][1]

    @property
    def last(self) -> int:
        """Highest index taken (-1: none)."""
        return self.runs[-1][1] if self.runs else -1

    def add(self, index: int) -> int:
        """Record ``index`` (not yet in); returns how many indices it skipped ahead."""
        skipped = max(0, index - self.last - 1)
        i = bisect.bisect_right(self.runs, [index, MAX_INDEX + 1])
        self.runs.insert(i, [index, index])
        # merge with the neighbours it touches
        if i + 1 < len(self.runs) and self.runs[i + 1][0] == index + 1:
            self.runs[i][1] = self.runs.pop(i + 1)[1]
        if i > 0 and self.runs[i - 1][1] == index - 1:
            self.runs[i - 1][1] = self.runs.pop(i)[1]
        return skipped

    def missing(self) -> int:
        """Count the indices below the last one never taken (gaps still open)."""
        return sum(b[0] - a[1] - 1 for a, b in zip(self.runs, self.runs[1:])) + \
            (self.runs[0][0] if self.runs else 0)


def write_all(fd: int, data: bytes) -> None:
    """Write all of ``data`` to ``fd`` (``os.write`` may take part of it), then fsync."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]
    os.fsync(fd)


class Journal:
    """
    Append-only JSON lines, each fsynced; ``offset`` is the byte length on disk.

    A disk that refuses a write (full, read-only, gone) changes nothing on disk:
    :meth:`append` cuts a part-written line off again and raises. :meth:`write`
    keeps what the disk refused (``pending``) and writes it, in order, before the
    next line, as a database keeps its log buffer until the disk takes it again;
    ``refused`` says why the disk refused the last write ('' once it took them all).
    """

    def __init__(self, path: str) -> None:
        self.path = str(path)
        os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
        self._fd: Optional[int] = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT,
                                          0o644)
        self.offset = os.lseek(self._fd, 0, os.SEEK_END)
        self.pending: List[bytes] = []  # lines the disk refused, oldest first
        self.refused = ''  # why the disk refused the last write ('' while it takes them)

    def append(self, line: str) -> None:
        """Append one line and make it durable before returning; OSError leaves none."""
        self._append(line.encode('utf-8') + b'\n')

    def _append(self, data: bytes) -> None:
        if self._fd is None:
            raise OSError(0, f'{self.path}: the journal is closed')
        try:
            write_all(self._fd, data)
        except OSError:
            try:
                os.ftruncate(self._fd, self.offset)  # all or nothing
            except OSError:
                pass  # a replay cuts a last line without its newline
            raise
        self.offset += len(data)

    def write(self, line: str) -> Optional[OSError]:
        """
        Append ``line`` after the lines still pending; keep it if the disk refuses.

        Returns None once everything is on disk, else the OSError that stopped it.
        """
        self.pending.append(line.encode('utf-8') + b'\n')
        return self.write_pending()

    def write_pending(self) -> Optional[OSError]:
        """Write the pending lines in order; None once all are on disk, else the OSError."""
        while self.pending:
            try:
                self._append(self.pending[0])
            except OSError as e:
                self.refused = e.strerror or str(e)
                return e
            self.pending.pop(0)
        self.refused = ''
        return None

    def close(self) -> None:
        """Close the file (pending lines are not written)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def replay(path: str, offset: int = 0) -> Iterator[Tuple[str, int]]:
    """
    ``(line, end offset)`` of each complete line from ``offset`` on.

    A last line without its newline was being written when the process died, so it
    was never learned: it is cut off the file.
    """
    if not os.path.exists(path):
        if offset:
            raise InputError('journal', path, f'missing, but the snapshot has {offset} bytes '
                             'of it')
        return
    size = os.path.getsize(path)
    if size < offset:
        raise InputError('journal', path, f'is {size} bytes, shorter than the {offset} the '
                         'snapshot has learned: not the journal of this snapshot')
    good = offset
    with open(path, 'rb') as f:
        f.seek(offset)
        for raw in f:
            if not raw.endswith(b'\n'):
                break
            good += len(raw)
            yield raw.decode('utf-8', errors='replace').rstrip('\n'), good
    if good < size:
        with open(path, 'r+b') as f:
            f.truncate(good)


class CheckpointLock:
    """
    One learner per checkpoint: an advisory lock on ``<checkpoint>.lock``.

    As databases lock their files (``fcntl.flock``, released by the kernel when the
    process ends, however it ends). The lock file names its holder; a second learner
    is refused with that name.
    """

    def __init__(self, checkpoint: str) -> None:
        import fcntl
        import socket
        self.path = checkpoint + '.lock'
        os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
        try:  # never through a symlink: it would write the holder's name elsewhere
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as e:
            raise InputError('checkpoint', checkpoint, f'cannot open its lock file '
                             f'{self.path}: {os.strerror(e.errno) if e.errno else e}'
                             + (' (a symbolic link: not followed)'
                                if os.path.islink(self.path) else '')) from None
        self.fd: Optional[int] = fd
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 200, 0).decode('utf-8', 'replace').strip()
            os.close(fd)
            holder = printable(holder[:200]) or 'another process'
            raise InputError('checkpoint', checkpoint, f'is in use by {holder}: one learner '
                             'per checkpoint') from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f'a learner, pid {os.getpid()} on {socket.gethostname()}\n'
                  .encode(), 0)

    def release(self) -> None:
        """Give the checkpoint up (the file stays; only the lock on it matters)."""
        if self.fd is not None:
            import fcntl
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None


def checkpoint_path(value: str, world: str = '') -> str:
    """
    Expand a ``checkpoint`` parameter: ``$ROS_HOME``, ``~``, ``{world}``.

    ``$ROS_HOME`` is ``~/.ros`` unless set, as for ROS logs; ``{world}`` is the
    learner's ``world`` made a file name (``default`` when it has none), so one
    setting keeps one checkpoint per world. Empty stays empty: nothing is saved.
    """
    if not value:
        return ''
    slug = ''.join(c if c.isalnum() or c in '-_.' else '_' for c in world) or 'default'
    home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    out = value.replace('{world}', slug).replace('${ROS_HOME}', home) \
        .replace('$ROS_HOME', home)
    return os.path.expanduser(os.path.expandvars(out))


def write_snapshot(path: str, data: Dict[str, Any]) -> None:
    """
    Write ``data`` as JSON atomically: a crash leaves the old file or the new one.

    The temporary file is created afresh (``O_EXCL | O_NOFOLLOW``), so that a symlink
    left at its name is replaced, never written through. OSError if the disk refuses;
    the old snapshot then stays.
    """
    tmp = path + '.tmp'
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    text = json.dumps(data, allow_nan=False).encode('utf-8')
    try:
        os.unlink(tmp)  # a crash's leftover, or a link planted there
    except FileNotFoundError:
        pass
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
    try:
        write_all(fd, text)
    except OSError:
        os.close(fd)
        os.unlink(tmp)
        raise
    os.close(fd)
    os.replace(tmp, path)


def read_snapshot(path: str, fmt: str) -> Dict[str, Any]:
    """Read a snapshot written by :func:`write_snapshot`; InputError if unreadable."""
    try:
        with open(path, encoding='utf-8') as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise InputError('checkpoint', path, f'unreadable: {str(e)[:200]}') from None
    except RecursionError:
        raise InputError('checkpoint', path, 'unreadable: nested too deeply') from None
    if not isinstance(data, dict) or data.get('format') != fmt:
        raise InputError('checkpoint', path, f'not a {fmt} snapshot')
    return data
