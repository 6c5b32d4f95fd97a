"""
A learning session: what a learner does with each presentation offered to it (no ROS).

The learner node, ``bumper-mdp learn``, the simulated teaching and the closed loop all
learn through :class:`LearningSession`, so one presentation stream gives one result
wherever it is learned. Per presentation (:meth:`LearningSession.offer`):

* a named one (``Presentation.source``) already seen is a ``repeat`` and is dropped;
* an index that skips ahead is a gap (presentations lost on the way), one that comes
  back to fill a gap is out of order; both are learned;
* with ``step_payoffs: ignore`` its step payoffs are set aside (the paper's learner);
* the estimator learns it (``learned``), holds it back as implausible (``held``),
  takes it as part of a lasting change (``change``), or refuses it (``refused``, and
  why). A refused one changes nothing but the count.
"""

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, List, Optional, Tuple

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.journal import SeenIndices
from bumper_mdp.io.presentations import MAX_INDEX, Presentation
from bumper_mdp.mdp.inverse import OnlineEstimator

#: Whether the learner uses the payoffs of single steps where a presentation has them.
STEP_PAYOFFS = ('use', 'ignore')
#: What a session counts, beside what its estimator counts.
COUNTS = ('repeats', 'gaps', 'out_of_order', 'refused', 'held', 'lost')


@dataclass(frozen=True)
class Outcome:
    """What became of one presentation offered to a :class:`LearningSession`."""

    kind: str                 # 'learned', 'held', 'change', 'repeat' or 'refused'
    why: str = ''             # with 'refused': the reason, naming the field
    z: float = math.nan       # the innovation in predicted sds (held: how far off)
    skipped: int = 0          # presentations of its source skipped before it (a gap)
    out_of_order: bool = False  # it came after a later one of its source


def session_of(source: str) -> str:
    """Return the session of a source name (``session#run``: the part before the run)."""
    return source.rpartition('#')[0] or source


def merged(runs: List[List[int]]) -> SeenIndices:
    """Return the indices of several sources' runs as one :class:`SeenIndices`."""
    out = SeenIndices()
    for a, b in sorted(runs):
        if out.runs and a <= out.runs[-1][1] + 1:
            out.runs[-1][1] = max(out.runs[-1][1], b)
        else:
            out.runs.append([a, b])
    return out


class LearningSession:
    """
    An estimator, the indices seen per source, and the counts of what was not learned.

    ``step_payoffs``: ``use`` (the default) learns each step's payoff where a
    presentation has one; ``ignore`` learns the totals only, as the paper does.
    The other keywords go to :class:`~bumper_mdp.mdp.inverse.OnlineEstimator`.
    """

    def __init__(self, m: int, K: int, step_payoffs: str = 'use', **estimator: Any) -> None:
        if step_payoffs not in STEP_PAYOFFS:
            raise InputError('step_payoffs', step_payoffs, f'must be one of '
                             f'{list(STEP_PAYOFFS)}')
        self.step_payoffs = step_payoffs
        self.est = OnlineEstimator(m, K, **estimator)
        self.seen: Dict[str, SeenIndices] = {}
        self.counts: Dict[str, int] = dict.fromkeys(COUNTS, 0)

    def is_repeat(self, source: Optional[Tuple[str, int]]) -> bool:
        """Whether a presentation named ``(source, index)`` was already offered."""
        if source is None:
            return False
        seen = self.seen.get(source[0])
        return seen is not None and source[1] in seen

    def offer(self, p: Presentation,
              before_learning: Optional[Callable[[], None]] = None) -> Outcome:
        """
        Learn one presentation unless it is a repeat; returns its :class:`Outcome`.

        ``before_learning`` is called once it is known not to be a repeat, before
        anything is learned (the learner node journals it then).
        """
        if self.is_repeat(p.source):
            self.counts['repeats'] += 1
            return Outcome('repeat')
        if before_learning is not None:
            before_learning()
        skipped, late = 0, False
        if p.source is not None:
            source, index = p.source
            seen = self.seen.get(source)
            if seen is None:
                # a recorder's new run goes on with its session's indices: it skips
                # what the session's runs before it have not sent, not those they have
                seen = self.seen[source] = SeenIndices()
                before = self.session_last(source)
                seen.add(index)
                skipped = max(0, index - before - 1)
            else:
                before = seen.last
                skipped = seen.add(index)
            if skipped:
                self.counts['gaps'] += 1
            else:
                late = index < before
                self.counts['out_of_order'] += late
        if self.step_payoffs == 'ignore':
            p = p.totals_only()
        try:
            update = self.est.update(p)
        except InputError as e:
            self.counts['refused'] += 1
            return Outcome('refused', str(e), skipped=skipped, out_of_order=late)
        self.counts['held'] += update.outcome == 'held'
        return Outcome(update.outcome, z=update.z, skipped=skipped, out_of_order=late)

    def session_last(self, source: str) -> int:
        """Return the highest index taken from the session of ``source`` (-1: none)."""
        name = session_of(source)
        return max((s.last for k, s in self.seen.items()
                    if k != source and session_of(k) == name), default=-1)

    def missing_per_source(self) -> Dict[str, int]:
        """
        Return, per source, the indices it skipped and has not sent since.

        Below its first index, only those its session's earlier runs did not send
        either (a restarted recorder goes on with the session's indices).
        """
        runs_of: Dict[str, List[Tuple[str, SeenIndices]]] = {}
        for source, seen in self.seen.items():
            runs_of.setdefault(session_of(source), []).append((source, seen))
        out = {}
        for group in runs_of.values():
            for source, seen in group:
                if not seen.runs:  # nothing seen: nothing skipped
                    out[source] = 0
                    continue
                first = seen.runs[0][0]
                before = max((r[1] for k, s in group if k != source for r in s.runs
                              if r[1] < first), default=-1)
                # seen.missing() counts all of 0..first-1; only before+1..first-1 are
                out[source] = seen.missing() - before - 1
        return out

    @property
    def missing(self) -> int:
        """
        Presentations skipped by their sessions and not come since.

        Counted per session, over its recorder's runs: a restarted recorder goes on
        with the session's indices, so its run's first index is no gap.
        """
        sessions: Dict[str, List[List[int]]] = {}
        for source, seen in self.seen.items():
            sessions.setdefault(session_of(source), []).extend(seen.runs)
        return sum(merged(runs).missing() for runs in sessions.values())

    # -- persistence ---------------------------------------------------------------------
    def to_dict(self) -> Dict[str, Any]:
        """Return the session as plain data: estimator, seen indices (runs), counts."""
        return {'seen': {k: v.runs for k, v in self.seen.items()}, 'counts': self.counts,
                'estimator': self.est.to_dict()}

    @classmethod
    def from_dict(cls, data: Dict[str, Any], m: int, K: int, step_payoffs: str = 'use',
                  where: str = 'checkpoint') -> 'LearningSession':
        """
        Inverse of :meth:`to_dict` for ``m`` states, ``K`` decisions; InputError if not.

        ``step_payoffs`` is the learner's setting now, not saved: a journal replayed
        after the snapshot is learned as what comes next will be.
        """
        try:
            record = data['estimator']
            if not isinstance(record, dict) or record.get('m') != m or record.get('K') != K:
                raise InputError(f'{where}: estimator.m, .K', (
                    record.get('m'), record.get('K')) if isinstance(record, dict) else record,
                    f'must be {m} states and {K} decisions')
            est = OnlineEstimator.from_dict(record)
            seen = {str(k): SeenIndices.from_runs(v, f'{where}: seen.{k}')
                    for k, v in data['seen'].items()}
            counts = {k: int(data['counts'].get(k, 0)) for k in COUNTS}
        except InputError:
            raise  # it names its field already
        except (KeyError, TypeError, ValueError, AttributeError, OverflowError) as e:
            raise InputError(where, 'session', f'malformed: {e}') from None
        for name, value in counts.items():
            if not 0 <= value <= MAX_INDEX:
                raise InputError(f'{where}: counts.{name}', value, f'must be a count in '
                                 f'0..{MAX_INDEX}')
        taken = sum(s.count for s in seen.values())
        if taken > est.offered + counts['refused']:
            # more seen than ever taken: journal lines would be dropped as repeats
            raise InputError(f'{where}: seen', f'{taken} indices', f'more than the '
                             f'{est.offered + counts["refused"]} presentations taken')
        session = cls(m, K, step_payoffs)
        session.est, session.seen, session.counts = est, seen, counts
        return session
