"""
A learner's files: its snapshot, the journal of what it learned after it, and their lock.

The learner (:class:`bumper_mdp.robot.learning.OnlineLearner`) keeps what it learned
in a :class:`LearnerStore`: the snapshot (``checkpoint``, written atomically), the
journal beside it (``<checkpoint minus .json>.journal.jsonl``: every presentation
learned, appended before it is learned) and a lock that keeps a second learner off
both. A restart reads the snapshot and replays the journal after the offset the
snapshot covers. A disk that refuses a write loses nothing learned: the journal keeps
the lines it could not write, in order, and no snapshot is written past them; it is
said once when it starts refusing and once when it takes them again. No ROS here.

Tests: test_learning.py, test_journal.py, test_hostile_files.py (a full disk).
"""

import os
import time
from typing import Any, Callable, Dict, Iterator, Optional, Protocol

from bumper_mdp.io.errors import loggable
from bumper_mdp.io.journal import (
    CheckpointLock, Journal, journal_path, read_snapshot, replay, write_snapshot)

#: The snapshot's format: a learner refuses a snapshot of another.
SNAPSHOT_FORMAT = 'bumper_mdp.learner/2'


class Log(Protocol):
    """Where the store says what happened: an rclpy logger, or anything with these."""

    def info(self, message: str) -> Any:
        """Say what happened."""

    def warn(self, message: str) -> Any:
        """Say what went wrong."""


class LearnerStore:
    """The files of one learner's ``checkpoint`` ('' : none, nothing is kept)."""

    def __init__(self, checkpoint: str, log: Log) -> None:
        self.checkpoint = checkpoint
        self.log = log
        self.lock: Optional[CheckpointLock] = None
        self.journal: Optional[Journal] = None
        self.save_error = ''  # why the last snapshot could not be written

    def take_lock(self) -> None:
        """Lock the checkpoint, before anything of it is read (InputError if held)."""
        self.lock = CheckpointLock(self.checkpoint)

    def snapshot(self) -> Optional[Dict[str, Any]]:
        """Return the snapshot as written, or None if there is none yet."""
        if not os.path.exists(self.checkpoint):
            return None
        data: Dict[str, Any] = read_snapshot(self.checkpoint, SNAPSHOT_FORMAT)
        return data

    def replay(self, offset: int) -> Iterator[str]:
        """Yield the journal's lines after ``offset``, the bytes a snapshot covers."""
        for line, _ in replay(journal_path(self.checkpoint), offset):
            yield line

    def open_journal(self) -> None:
        """Append to the journal from now on (after what was replayed)."""
        self.journal = Journal(journal_path(self.checkpoint))

    def append(self, line: str) -> None:
        """Journal one presentation's line; a disk that refuses it keeps it pending."""
        if self.journal is not None:
            was = self.journal.refused
            self.disk(was, self.journal.write(line))

    def disk(self, was: str, error: Optional[OSError]) -> None:
        """
        Say when the disk starts refusing the journal, and when it takes it again.

        ``was``: the journal's ``refused`` before the write that gave ``error``.
        Meanwhile learning goes on: the lines the disk refused wait in the journal
        (``pending``), in order, and no snapshot is written past them.
        """
        if error is not None and not was:
            self.log.warn(loggable(
                f'cannot write the journal {self.journal.path if self.journal else ""}: '
                f'{error.strerror or error}; learning goes on, and the presentations '
                'learned meanwhile are written when the disk takes them (until then a '
                'crash loses them here: their recorder still has them)'))
        elif error is None and was:
            self.log.info('the journal is written again: every presentation learned is '
                          'on disk')

    def save(self, data: Callable[[int], Dict[str, Any]]) -> Optional[str]:
        """
        Write a snapshot (atomic) covering the journal so far; return why not, if not.

        ``data(offset)``: the snapshot, given the journal offset it covers. The lines
        the disk refused are written first; while any is pending no snapshot is
        written. A disk that refuses the snapshot leaves the old one in place; it is
        said once.
        """
        if not self.checkpoint:
            return 'no checkpoint parameter set'
        if self.journal is not None and self.journal.pending:
            was = self.journal.refused
            self.disk(was, self.journal.write_pending())
            if self.journal.pending:
                return (f'not saved: {len(self.journal.pending)} presentations learned '
                        f'are not in the journal yet ({self.journal.refused})')
        try:
            write_snapshot(self.checkpoint,
                           data(self.journal.offset if self.journal else 0))
        except OSError as e:
            why = f'cannot write the snapshot {self.checkpoint}: {e.strerror or e}'
            if why != self.save_error:
                self.log.warn(loggable(why + '; the last one stays, learning goes on'))
            self.save_error = why
            return why
        if self.save_error:
            self.log.info(f'snapshot written again to {self.checkpoint}')
        self.save_error = ''
        return None

    def set_aside(self) -> str:
        """
        Move the journal to a new ``.reset`` name and start an empty one; return the name.

        ``<journal>.<time>.reset``, then ``.2.reset``, ... within one second: a reset
        never overwrites another. OSError if the disk refuses (nothing is moved then).
        """
        assert self.journal is not None
        error = self.journal.write_pending()
        if error is not None:
            raise error
        path = self.journal.path
        stamp = time.strftime('%Y%m%d_%H%M%S')
        for n in range(1, 10_000):
            old = f'{path}.{stamp}{"" if n == 1 else f".{n}"}.reset'
            try:
                os.link(path, old)  # fails if ``old`` exists: never overwrites
                break
            except FileExistsError:
                continue
        else:
            raise OSError(0, f'{path}: every reset name of {stamp} is taken')
        self.journal.close()
        os.unlink(path)
        self.journal = Journal(path)
        return old

    def close(self, save: Callable[[], Optional[str]]) -> None:
        """Write a last snapshot (``save``), so the next start replays nothing; unlock."""
        if self.journal is not None:
            why = save()
            if why and self.journal.pending:
                self.log.warn(f'stopping with {len(self.journal.pending)} presentations '
                              f'learned but not on disk: {why}')
            self.journal.close()
            self.journal = None
        self.release()

    def release(self) -> None:
        """Free the checkpoint's lock, if held."""
        if self.lock is not None:
            self.lock.release()
            self.lock = None
