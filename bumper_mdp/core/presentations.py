"""
Presentations files (JSONL): one teaching session a line, with names.

``{"states": [...], "decisions": [...], "payoff": v}``: ``decisions[n]`` was taken
in ``states[n]`` and led to ``states[n+1]``, so ``states`` is one entry longer.
"""

import json
import math
import os

from bumper_mdp.core.errors import InputError
from bumper_mdp.core.inverse import Presentation


def presentation_from_obj(obj, states, decisions):
    """Turn a decoded JSON object into a 0-based Presentation; InputError names the field."""
    if not isinstance(obj, dict):
        raise InputError('presentation', obj, 'must be a JSON object')
    for field in ('states', 'decisions', 'payoff'):
        if field not in obj:
            raise InputError(field, None, 'missing')
    payoff = obj['payoff']
    if isinstance(payoff, bool) or not isinstance(payoff, (int, float)) or \
            not math.isfinite(payoff):
        raise InputError('payoff', payoff, 'must be a finite number')
    idx = []
    for field, names in (('states', states), ('decisions', decisions)):
        values = obj[field]
        if not isinstance(values, list):
            raise InputError(field, values, 'must be a list of names')
        out = []
        for n, name in enumerate(values):
            if name not in names:
                raise InputError(f'{field}[{n}]', name, f'unknown name, expected one of '
                                 f'{list(names)}')
            out.append(names.index(name))
        idx.append(tuple(out))
    p = Presentation(idx[0], idx[1], float(payoff))
    return p.check(len(states), len(decisions))


def presentation_to_obj(p, states, decisions):
    """Inverse of :func:`presentation_from_obj`."""
    return {'states': [states[i] for i in p.states],
            'decisions': [decisions[k] for k in p.decisions], 'payoff': p.payoff}


def load_obj(line):
    """Decode one line's JSON; InputError ``json`` if it is not valid JSON."""
    try:
        return json.loads(line)
    except json.JSONDecodeError as e:
        raise InputError('json', line[:60], f'not valid JSON: {e.msg}') from None


def parse_line(line, states, decisions):
    """Parse one JSONL line (also the payload of the ``presentations`` topic)."""
    return presentation_from_obj(load_obj(line), states, decisions)


def read_jsonl(path, states, decisions):
    """
    Read a presentations file; returns ``(presentations, errors)``.

    A malformed line is reported as ``path:line: message`` and skipped; the good
    lines are still used.
    """
    good, errors = [], []
    with open(path, encoding='utf-8') as f:
        for lineno, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                good.append(parse_line(line, states, decisions))
            except InputError as e:
                errors.append(f'{path}:{lineno}: {e}')
    return good, errors


def dumps(p, states, decisions, extra=None):
    """One JSONL line (no newline) for a presentation, with optional extra fields."""
    obj = presentation_to_obj(p, states, decisions)
    obj.update(extra or {})
    return json.dumps(obj, separators=(',', ':'))


class JsonlWriter:
    """Appends presentations, each flushed and fsynced: on disk once written."""

    def __init__(self, path, states, decisions):
        self.states, self.decisions = states, decisions
        self._f = open(path, 'a', encoding='utf-8')

    def write(self, p, extra=None):
        """Append one presentation (and ``extra`` fields) and make it durable."""
        self._f.write(dumps(p, self.states, self.decisions, extra) + '\n')
        self._f.flush()
        os.fsync(self._f.fileno())

    def close(self):
        """Close the file."""
        self._f.close()


def write_jsonl(path, presentations, states, decisions):
    """Write a whole presentations file."""
    with open(path, 'w', encoding='utf-8') as f:
        for p in presentations:
            f.write(dumps(p, states, decisions) + '\n')
