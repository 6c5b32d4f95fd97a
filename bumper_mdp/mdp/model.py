"""
The controlled Markov chain: named states and decisions, P[k][i][j], R[k][i][j].

Arrays are 0-based: ``P[k, i, j]`` is the probability that the next bump is in state
``j`` after decision ``k`` in state ``i``; ``R[k, i, j]`` is that step's payoff.
People see 1-based numbers or the names.
"""

from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Optional, Sequence, Set, Tuple

import numpy as np
import yaml

from bumper_mdp.io.errors import InputError, ModelError
from bumper_mdp.io.files import read_yaml
from bumper_mdp.mdp.context import ContextStates, DEFAULT_CONTEXT, zone_names

ROW_SUM_TOLERANCE = 1e-9


def check_names(field: str, names: Any) -> Tuple[str, ...]:
    """Return ``names`` as a tuple of unique, non-empty strings, or raise ModelError."""
    if not isinstance(names, (list, tuple)) or not names:
        raise ModelError(field, names, 'must be a non-empty list of names')
    for n, name in enumerate(names):
        if not isinstance(name, str) or not name.strip():
            raise ModelError(f'{field}[{n}]', name, 'must be a non-empty string')
    seen: Set[str] = set()
    for name in names:
        if name in seen:
            raise ModelError(field, name, 'names must be unique')
        seen.add(name)
    return tuple(names)


def _array(field: str, value: Any, shape: Tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(field, value, f'must be a numeric array of shape {shape}') from None
    if arr.shape != shape:
        raise ModelError(field, f'shape {arr.shape}', f'must have shape {shape} (K, m, m)'
                         if len(shape) == 3 else f'must have shape {shape}')
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        idx = ''.join(f'[{i}]' for i in bad[0])
        raise ModelError(f'{field}{idx}', float(arr[tuple(bad[0])]), 'must be a finite number')
    return arr


def check_stochastic(field: str, arr: np.ndarray) -> None:
    """Check that the last axis of ``arr`` holds probability rows; raise ModelError."""
    neg = np.argwhere(arr < 0)
    if neg.size:
        idx = ''.join(f'[{i}]' for i in neg[0])
        raise ModelError(f'{field}{idx}', float(arr[tuple(neg[0])]), 'must not be negative')
    sums = arr.sum(axis=-1)
    off = np.abs(sums - 1.0) > ROW_SUM_TOLERANCE
    if arr.ndim == 1 and off:
        raise ModelError(field, float(sums), f'must sum to 1 within {ROW_SUM_TOLERANCE:g}')
    bad = np.argwhere(off)
    if bad.size:
        idx = ''.join(f'[{i}]' for i in bad[0])
        raise ModelError(f'{field}{idx}', float(sums[tuple(bad[0])]),
                         f'row must sum to 1 within {ROW_SUM_TOLERANCE:g}')


@dataclass(frozen=True)
class ControlledMarkovChain:
    """A validated controlled Markov chain with m states and K decisions."""

    states: Tuple[str, ...]
    decisions: Tuple[str, ...]
    P: np.ndarray
    R: np.ndarray
    start: Optional[np.ndarray] = None
    #: Optional: the turn (rad, + = left) of each decision, for a model family over
    #: the angle (:class:`bumper_mdp.robot.discovery.AngleFamily`).
    turn_angles: Optional[Tuple[float, ...]] = None
    #: The context kind of the states (:mod:`bumper_mdp.mdp.context`): ``states`` are
    #: then the zones times its labels, named ``zone|label``, zone-major.
    context: str = DEFAULT_CONTEXT

    def __post_init__(self) -> None:
        states = check_names('states', self.states)
        if self.context != DEFAULT_CONTEXT:
            try:
                names = ContextStates.of(zone_names(states), self.context).names
            except InputError as e:
                raise ModelError(e.field, e.value, e.reason) from None
            if names != states:
                raise ModelError('states', list(states), f'must be the zones under context '
                                 f'{self.context}: {list(names)}')
        decisions = check_names('decisions', self.decisions)
        shape = (len(decisions), len(states), len(states))
        P = _array('P', self.P, shape)
        check_stochastic('P', P)
        R = _array('R', self.R, shape)
        start = self.start
        if start is not None:
            start = _array('start', start, (len(states),))
            check_stochastic('start', start)
        turn_angles = self.turn_angles
        if turn_angles is not None:
            from bumper_mdp.mdp.angles import check_turn_angles
            try:
                turn_angles = tuple(check_turn_angles(turn_angles, decisions))
            except InputError as e:
                raise ModelError(e.field, e.value, e.reason) from None
        for name, value in (('states', states), ('decisions', decisions), ('P', P),
                            ('R', R), ('start', start), ('turn_angles', turn_angles)):
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def zones(self) -> Tuple[str, ...]:
        """Return the bumper zones the states are of (the states, without a context)."""
        return zone_names(self.states) if self.context != DEFAULT_CONTEXT else self.states

    @property
    def m(self) -> int:
        """Return the number of states m."""
        return len(self.states)

    @property
    def K(self) -> int:
        """Return the number of decisions K."""
        return len(self.decisions)

    @property
    def r(self) -> np.ndarray:
        """Return the expected one-step payoff ``r[k, i] = sum_j P R``, shape (K, m)."""
        return np.asarray(np.einsum('kij,kij->ki', self.P, self.R))

    def strategy_names(self, strategy: Iterable[int]) -> List[str]:
        """Decision names of a 0-based strategy, one per state."""
        return [self.decisions[k] for k in strategy]

    def to_dict(self) -> Dict[str, Any]:
        """Plain-data form, the same layout as the YAML model file."""
        out: Dict[str, Any] = {
            'states': list(self.zones), 'decisions': list(self.decisions),
            'P': self.P.tolist(), 'R': self.R.tolist()}
        if self.context != DEFAULT_CONTEXT:
            out['context'] = self.context
        if self.start is not None:
            out['start'] = self.start.tolist()
        if self.turn_angles is not None:
            out['turn_angles'] = list(self.turn_angles)
        return out


def model_from_dict(data: Any, source: str = 'model') -> ControlledMarkovChain:
    """Build a model from the YAML layout; raise ModelError naming the field."""
    if not isinstance(data, dict):
        raise ModelError(source, type(data).__name__, 'must be a mapping with states, '
                         'decisions, P and R')
    known = ('states', 'decisions', 'P', 'R', 'start', 'description', 'turn_angles',
             'context')
    unknown = [k for k in data if k not in known]
    if unknown:
        raise ModelError(str(unknown[0]), data[unknown[0]], 'unknown field')
    for field in ('states', 'decisions', 'P', 'R'):
        if field not in data:
            raise ModelError(field, None, 'missing')
    context = data.get('context', DEFAULT_CONTEXT)
    states = data['states']
    if context != DEFAULT_CONTEXT:  # the file names the zones; the states are theirs
        try:
            states = ContextStates.of(check_names('states', states), context).names
        except InputError as e:
            raise ModelError(e.field, e.value, e.reason) from None
    return ControlledMarkovChain(states=states, decisions=data['decisions'],
                                 P=data['P'], R=data['R'], start=data.get('start'),
                                 turn_angles=data.get('turn_angles'), context=context)


def load_model(path: str) -> ControlledMarkovChain:
    """Load and validate a YAML model file (docs/interfaces.md, 'Model files')."""
    data = read_yaml(path, 'model', ModelError)
    try:
        return model_from_dict(data)
    except ModelError as e:
        raise ModelError(f'{path}: {e.field}', e.value, e.reason) from None


def save_model(model: ControlledMarkovChain, path: str) -> None:
    """Write a model as YAML in the documented layout."""
    with open(path, 'w', encoding='utf-8') as f:
        yaml.safe_dump(model.to_dict(), f, sort_keys=False, default_flow_style=None)


def check_same_names(field: str, value: Any, model: ControlledMarkovChain,
                     other: ControlledMarkovChain) -> None:
    """Refuse ``other`` (named by ``field`` and ``value``) unless it has ``model``'s names."""
    if other.states != model.states or other.decisions != model.decisions:
        raise ModelError(field, value, 'must have the same states and decisions as the '
                         'model')


def random_model(m: int, K: int, rng: np.random.Generator, self_loop: Optional[float] = None,
                 density: float = 1.0, payoff_scale: float = 100.0) -> ControlledMarkovChain:
    """
    Draw a random model (for benchmarks and property tests).

    ``self_loop`` near 1 gives a slowly mixing chain (the robot mostly stays in one
    sensor state); ``density`` < 1 makes rows sparse (each row keeps its diagonal and
    its first column, so every strategy's chain stays unichain).
    """
    P = rng.random((K, m, m))
    if density < 1.0:
        mask = rng.random((K, m, m)) < density
        idx = np.arange(m)
        mask[:, idx, idx] = True
        mask[:, :, 0] = True  # every state reaches state 1: every strategy is unichain
        P = P * mask
    P /= P.sum(axis=2, keepdims=True)
    if self_loop is not None:
        P *= 1.0 - self_loop
        idx = np.arange(m)
        P[:, idx, idx] += self_loop
    P /= P.sum(axis=2, keepdims=True)
    R = rng.random((K, m, m)) * payoff_scale
    names = tuple(f's{i + 1}' for i in range(m))
    decisions = tuple(f'd{k + 1}' for k in range(K))
    return ControlledMarkovChain(names, decisions, P, R)


def describe_strategy(strategy: Iterable[int], states: Sequence[str],
                      decisions: Sequence[str]) -> str:
    """Show a strategy to people: ``(1,2): left_bumper -> back_turn_left, ...``."""
    return format_strategy(strategy) + ': ' + ', '.join(
        f'{s} -> {decisions[k]}' for s, k in zip(states, strategy))


def format_strategy(strategy: Iterable[int]) -> str:
    """Show a 0-based strategy as the paper does: ``(1,2)``; unknown entries as ``?``."""
    return '(' + ','.join('?' if k < 0 else str(int(k) + 1) for k in strategy) + ')'
