"""
Presentations: the record of one teaching session, and their files (JSONL).

``{"states": [...], "decisions": [...], "payoff": v}``: ``decisions[n]`` was taken
in ``states[n]`` and led to ``states[n+1]``, so ``states`` is one entry longer.
``step_payoffs`` (optional): the payoff of each step, one per decision, ``null`` for a
step without its own; with every step given, ``payoff`` is their sum (within
:data:`SUM_TOLERANCE`). Other fields are kept and ignored; on the ``presentations``
topic ``session``, ``run`` and ``index`` name the presentation (see :func:`presentation_id`).
"""

import dataclasses
from dataclasses import dataclass
import json
import math
import os
from typing import Any, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from bumper_mdp.io.errors import InputError

#: Longest session or run name accepted on the topic.
MAX_NAME = 256
#: Largest presentation index accepted (a JSON integer every reader keeps exactly).
MAX_INDEX = 2**53


@dataclass(frozen=True)
class PayoffKind:
    """
    What a presentation's payoff measures (its ``payoff_kind``), and its rules.

    ``measured``: how the recorder gets it: ``path`` (forward travel on the odometry,
    at each bump), ``area`` (the ``coverage`` topic, at each bump) or ``score`` (the
    operator types it: ``operator_score``, and per reaction ``reaction_score``).
    ``nonnegative``: neither the payoff nor any step's can be below 0.
    """

    name: str
    measured: str
    nonnegative: bool
    unit: str

    @property
    def scored(self) -> bool:
        """Whether the operator gives it (the score keys and prompts are for it)."""
        return self.measured == 'score'


#: Every payoff kind, by name: the recorder, the learner and the teleop ask these.
PAYOFF_KINDS = {k.name: k for k in (
    PayoffKind('useful_path', 'path', True, 'm'),
    PayoffKind('coverage', 'area', True, 'm^2'),
    PayoffKind('operator_score', 'score', False, 'points'),
)}
#: Their names (a parameter's choices).
PAYOFFS = tuple(PAYOFF_KINDS)
#: Beyond what any payoff per step can be (m, m^2 or a score): refused outright, so no
#: sum or square the learner forms from accepted payoffs can overflow.
MAX_STEP_PAYOFF = 1e6
#: ``payoff`` and the sum of ``step_payoffs`` may differ by this share of the sum of
#: their magnitudes (at least 1e-9 absolute): the rounding of a recorder's differences.
SUM_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Presentation:
    """
    One teaching session: ``decisions[n]`` taken in ``states[n]`` led to ``states[n+1]``.

    States and decisions are 0-based indices; ``payoff`` is the session's total.
    ``nonnegative``: its payoff cannot be negative by what it measures (a path or an
    area, :attr:`PayoffKind.nonnegative`), nor can the payoff of any of its steps.
    ``kind``: what the payoff measures (:data:`PAYOFFS`; None: not said). A learner
    learns one kind; it is not part of the presentation's identity. ``source``:
    ``(session or session#run, index)`` where the record names them (a recorder's
    presentation), so a replay drops a repeat as the learner node does.
    ``step_payoffs``: the payoff of each step (None for a step without its own), or
    None when the presentation has only its total, as in the paper.
    ``turns``: the turn each reaction actually drove (rad, + = left, REP 103), or
    None: ``decisions[n]`` is its nearest named decision, ``turns[n]`` the reaction
    itself, which reaction discovery learns from.
    """

    states: Tuple[int, ...]
    decisions: Tuple[int, ...]
    payoff: float
    nonnegative: bool = False
    kind: Optional[str] = dataclasses.field(default=None, compare=False)
    source: Optional[Tuple[str, int]] = dataclasses.field(default=None, compare=False)
    step_payoffs: Optional[Tuple[Optional[float], ...]] = None
    turns: Optional[Tuple[float, ...]] = None

    def check(self, m: int, K: int) -> 'Presentation':
        """Raise InputError naming the field if this does not fit m states, K decisions."""
        if len(self.states) != len(self.decisions) + 1:
            raise InputError('states', len(self.states), 'must have one entry more than '
                             f'decisions ({len(self.decisions)})')
        if not self.decisions:
            raise InputError('decisions', [], 'must not be empty')
        for field, values, n in (('states', self.states, m), ('decisions', self.decisions, K)):
            for idx, v in enumerate(values):
                if not (isinstance(v, (int, np.integer)) and 0 <= v < n):
                    raise InputError(f'{field}[{idx}]', v, f'must be an index in 0..{n - 1}')
        if not np.isfinite(self.payoff):
            raise InputError('payoff', self.payoff, 'must be a finite number')
        if self.nonnegative and self.payoff < 0.0:
            raise InputError('payoff', self.payoff, 'cannot be negative: it is a path or '
                             'an area')
        steps = len(self.decisions)
        if abs(self.payoff) > MAX_STEP_PAYOFF * steps:
            raise InputError('payoff', self.payoff, f'beyond any payoff of {steps} steps '
                             f'(at most {MAX_STEP_PAYOFF:g} per step)')
        if self.step_payoffs is not None:
            self._check_steps(steps)
        if self.turns is not None:
            if len(self.turns) != steps:
                raise InputError('turns', f'{len(self.turns)} entries', f'must have one per '
                                 f'decision ({steps})')
            for n, a in enumerate(self.turns):
                if abs(finite_number(f'turns[{n}]', a)) > math.pi + 1e-9:
                    raise InputError(f'turns[{n}]', a, 'must be a turn in [-pi, pi] rad')
        return self

    def _check_steps(self, steps: int) -> None:
        values = self.step_payoffs
        assert values is not None
        if len(values) != steps:
            raise InputError('step_payoffs', f'{len(values)} entries', f'must have one per '
                             f'decision ({steps}), null for a step without a payoff')
        given: List[float] = []
        for n, raw in enumerate(values):
            if raw is None:
                continue
            v = finite_number(f'step_payoffs[{n}]', raw)
            if abs(v) > MAX_STEP_PAYOFF:
                raise InputError(f'step_payoffs[{n}]', v, f'beyond any payoff of a step '
                                 f'(at most {MAX_STEP_PAYOFF:g})')
            if self.nonnegative and v < 0.0:
                raise InputError(f'step_payoffs[{n}]', v, 'cannot be negative: it is a '
                                 'path or an area')
            given.append(v)
        total = math.fsum(given)
        tolerance = max(1e-9, SUM_TOLERANCE * (math.fsum(map(abs, given)) + abs(self.payoff)))
        if len(given) == steps and abs(total - self.payoff) > tolerance:
            raise InputError('step_payoffs', f'sum {total:.12g}', f'must equal payoff '
                             f'{self.payoff:.12g} (within {tolerance:.3g})')
        if self.nonnegative and self.payoff - total < -tolerance:
            raise InputError('step_payoffs', f'sum {total:.12g}', f'exceeds payoff '
                             f'{self.payoff:.12g}: the steps without a payoff would be '
                             'negative')

    @property
    def scored_steps(self) -> int:
        """How many steps carry a payoff of their own (0 without ``step_payoffs``)."""
        return 0 if self.step_payoffs is None else \
            sum(v is not None for v in self.step_payoffs)

    def totals_only(self) -> 'Presentation':
        """Return this presentation without its step payoffs, as the paper sees it."""
        return self if self.step_payoffs is None else \
            dataclasses.replace(self, step_payoffs=None)


def finite_number(field: str, value: Any) -> float:
    """``float(value)`` for a JSON number that is finite as a float; InputError if not."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(field, value, 'must be a number')
    try:
        out = float(value)
    except OverflowError:
        raise InputError(field, value, 'is too large for a float') from None
    if not math.isfinite(out):
        raise InputError(field, value, 'must be a finite number')
    return out


def presentation_from_obj(obj: Any, states: Sequence[str],
                          decisions: Sequence[str]) -> Presentation:
    """Turn a decoded JSON object into a 0-based Presentation; InputError names the field."""
    if not isinstance(obj, dict):
        raise InputError('presentation', obj, 'must be a JSON object')
    for field in ('states', 'decisions', 'payoff'):
        if field not in obj:
            raise InputError(field, None, 'missing')
    payoff = finite_number('payoff', obj['payoff'])
    kind = obj.get('payoff_kind')
    if kind is not None and kind not in PAYOFFS:
        raise InputError('payoff_kind', kind, f'must be one of {list(PAYOFFS)}')
    idx: List[Tuple[int, ...]] = []
    for field, names in (('states', states), ('decisions', decisions)):
        values = obj[field]
        if not isinstance(values, list):
            raise InputError(field, values, 'must be a list of names')
        out = []
        for n, name in enumerate(values):
            if not isinstance(name, str) or name not in names:
                raise InputError(f'{field}[{n}]', name, f'unknown name, expected one of '
                                 f'{list(names)}')
            out.append(names.index(name))
        idx.append(tuple(out))
    given_steps, steps = obj.get('step_payoffs'), None
    if given_steps is not None:
        if not isinstance(given_steps, list):
            raise InputError('step_payoffs', given_steps, 'must be a list of numbers or '
                             'nulls')
        steps = tuple(None if v is None else finite_number(f'step_payoffs[{n}]', v)
                      for n, v in enumerate(given_steps))
    given_turns, turns = obj.get('turns'), None
    if given_turns is not None:
        if not isinstance(given_turns, list):
            raise InputError('turns', given_turns, 'must be a list of angles (rad)')
        turns = tuple(finite_number(f'turns[{n}]', v) for n, v in enumerate(given_turns))
    source: Optional[Tuple[str, int]] = None
    if 'session' in obj and 'index' in obj:
        try:
            source = presentation_id(obj)
        except InputError:
            source = None  # a file's line without a usable name: learned, never a repeat
    nonnegative = kind is not None and PAYOFF_KINDS[kind].nonnegative
    p = Presentation(idx[0], idx[1], payoff, nonnegative, kind, source,
                     steps, turns)
    return p.check(len(states), len(decisions))


def presentation_to_obj(p: Presentation, states: Sequence[str],
                        decisions: Sequence[str]) -> Dict[str, Any]:
    """Inverse of :func:`presentation_from_obj`."""
    obj: Dict[str, Any] = {'states': [states[i] for i in p.states],
                           'decisions': [decisions[k] for k in p.decisions],
                           'payoff': p.payoff}
    if p.step_payoffs is not None:
        obj['step_payoffs'] = list(p.step_payoffs)
    if p.turns is not None:
        obj['turns'] = list(p.turns)
    return obj


def presentation_id(obj: Dict[str, Any]) -> Tuple[str, int]:
    """
    ``(source, index)`` of a presentation on the topic; InputError names a bad field.

    ``session`` (a non-empty string) and ``index`` (an integer in 0..2**53) are
    required; ``run`` (a string, the recorder's run) is optional. The source is
    ``session`` or ``session#run``: presentations of one source are numbered
    0, 1, 2, ... by its recorder.
    """
    session, index, run = obj.get('session'), obj.get('index'), obj.get('run', '')
    if not isinstance(session, str) or not 0 < len(session) <= MAX_NAME:
        raise InputError('session', session, f'must be a non-empty string of at most '
                         f'{MAX_NAME} characters')
    if not isinstance(run, str) or len(run) > MAX_NAME:
        raise InputError('run', run, f'must be a string of at most {MAX_NAME} characters')
    if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index <= MAX_INDEX:
        raise InputError('index', index, f'must be an integer in 0..{MAX_INDEX}')
    return (f'{session}#{run}' if run else session), index


def load_obj(line: str) -> Any:
    """Decode one line's JSON; InputError ``json`` if it is not valid or too deep."""
    try:
        return json.loads(line)
    except json.JSONDecodeError as e:
        raise InputError('json', line[:60], f'not valid JSON: {e.msg}') from None
    except RecursionError:
        raise InputError('json', line[:60], 'nested too deeply') from None
    except ValueError as e:  # e.g. an integer of more digits than Python converts
        raise InputError('json', line[:60], str(e)[:120]) from None


def parse_line(line: str, states: Sequence[str], decisions: Sequence[str]) -> Presentation:
    """Parse one JSONL line (also the payload of the ``presentations`` topic)."""
    return presentation_from_obj(load_obj(line), states, decisions)


def iter_lines(path: 'os.PathLike[str] | str'
               ) -> Iterator[Tuple[int, Union[str, InputError]]]:
    """``(line number, text)`` of each non-blank line; a line not in UTF-8 is an error."""
    with open(path, 'rb') as f:
        for lineno, raw in enumerate(f, 1):
            try:
                text = raw.decode('utf-8')
            except UnicodeDecodeError as e:
                yield lineno, InputError('encoding', raw[:40], f'not UTF-8 ({e.reason})')
                continue
            if text.strip():
                yield lineno, text


def read_jsonl(path: 'os.PathLike[str] | str', states: Sequence[str],
               decisions: Sequence[str]) -> Tuple[List[Presentation], List[str]]:
    """
    Read a presentations file; returns ``(presentations, errors)``.

    A malformed line is reported as ``path:line: field: reason (got value)`` and
    skipped; the good lines are still used.
    """
    good: List[Presentation] = []
    errors: List[str] = []
    for lineno, line in iter_lines(path):
        try:
            if isinstance(line, InputError):
                raise line
            good.append(parse_line(line, states, decisions))
        except InputError as e:
            errors.append(f'{path}:{lineno}: {e}')
    return good, errors


def dumps(p: Presentation, states: Sequence[str], decisions: Sequence[str],
          extra: Optional[Dict[str, Any]] = None) -> str:
    """One JSONL line (no newline) for a presentation, with optional extra fields."""
    obj = presentation_to_obj(p, states, decisions)
    obj.update(extra or {})
    return json.dumps(obj, separators=(',', ':'))


def session_lines(path: str, session: str) -> List[Tuple[int, str]]:
    """``(index, line)`` of each named presentation of ``session`` in a file, in order."""
    out: List[Tuple[int, str]] = []
    if not os.path.exists(path):
        return out
    for _, line in iter_lines(path):
        try:
            if not isinstance(line, str):
                continue
            obj = load_obj(line)
            if isinstance(obj, dict) and obj.get('session') == session:
                out.append((presentation_id(obj)[1], line.strip()))
        except InputError:
            continue
    return out


def write_jsonl(path: 'os.PathLike[str] | str', presentations: Iterable[Presentation],
                states: Sequence[str], decisions: Sequence[str]) -> None:
    """Write a whole presentations file."""
    with open(path, 'w', encoding='utf-8') as f:
        for p in presentations:
            f.write(dumps(p, states, decisions) + '\n')
