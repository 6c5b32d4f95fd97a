"""
A simulated operator, and the chain it drives: the offline teaching sessions.

The same :class:`ScriptedOperator` decides in ``bumper-mdp simulate`` and in the
``scripted_operator`` node, so offline and live sessions are drawn alike.
"""

import math
from typing import Callable, List, Optional, Sequence, Tuple, TYPE_CHECKING

import numpy as np

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import Presentation
from bumper_mdp.mdp.model import check_same_names

if TYPE_CHECKING:
    from bumper_mdp.mdp.model import ControlledMarkovChain

#: A pure strategy: a 0-based decision per state.
Strategy = Tuple[int, ...]


def parse_strategies(text: str, m: int, K: int) -> List[Strategy]:
    """Parse ``"1,1 2,2"`` (1-based, one decision per state) into 0-based tuples."""
    out = []
    for word in text.split():
        try:
            f = tuple(int(x) - 1 for x in word.split(','))
        except ValueError:
            raise InputError('strategies', word, 'must be comma-separated decision '
                             'numbers') from None
        if len(f) != m or not all(0 <= k < K for k in f):
            raise InputError('strategies', word, f'must have {m} decision numbers in 1..{K}')
        out.append(f)
    if not out:
        raise InputError('strategies', text, 'must name at least one strategy')
    return out


def random_strategy(rng: np.random.Generator, m: int, K: int) -> Strategy:
    """Draw a pure strategy uniformly (0-based; K**m of them, never enumerated)."""
    return tuple(int(k) for k in rng.integers(K, size=m))


class ScriptedOperator:
    """
    Picks a pure strategy per presentation; with ``epsilon`` it mixes.

    With probability ``epsilon`` per step it takes a random *other* decision, as a
    real operator who does not "feel" the strategy would.
    """

    def __init__(self, m: int, K: int, rng: np.random.Generator,
                 strategies: Optional[Sequence[Strategy]] = None,
                 epsilon: float = 0.0) -> None:
        if not 0.0 <= epsilon <= 1.0:
            raise InputError('epsilon', epsilon, 'must be in [0, 1]')
        self.m, self.K, self.rng = m, K, rng
        # None: any pure strategy, drawn uniformly (K**m of them: never enumerated)
        self.strategies = list(strategies) if strategies else None
        self.epsilon = float(epsilon)
        self.current: Strategy = ()
        self.new_presentation()

    def new_presentation(self) -> Strategy:
        """Draw the strategy demonstrated in the next presentation."""
        if self.strategies is None:
            self.current = random_strategy(self.rng, self.m, self.K)
        else:
            self.current = self.strategies[int(self.rng.integers(len(self.strategies)))]
        return self.current

    def decide(self, state: int) -> int:
        """0-based decision in 0-based ``state``."""
        k = self.current[state]
        if self.K > 1 and self.epsilon > 0.0 and self.rng.random() < self.epsilon:
            k = (k + 1 + int(self.rng.integers(self.K - 1))) % self.K
        return int(k)


def simulate(model: 'ControlledMarkovChain', presentations: int, steps: int,
             rng: np.random.Generator, strategies: Optional[Sequence[Strategy]] = None,
             epsilon: float = 0.0, drift_model: Optional['ControlledMarkovChain'] = None,
             drift_at: Optional[int] = None,
             teacher: Optional[Callable[[List[Presentation]], Optional[Strategy]]] = None,
             step_noise: float = 0.0, with_step_payoffs: bool = False,
             noise_rng: Optional[np.random.Generator] = None) -> List[Presentation]:
    """
    Simulate ``presentations`` sessions of ``steps`` decisions by a scripted operator.

    The run is continuous: each presentation starts in the state where the last one
    ended. From presentation ``drift_at`` (0-based) on, ``drift_model`` is the truth.
    ``teacher(done)``, given the presentations so far, may return the strategy to
    demonstrate in the next one (None: the operator draws one as usual).
    ``step_noise``: the sd of a normal noise on each step's payoff ``R[k, i, j]``
    (0: none, and no draw for it); ``with_step_payoffs``: each presentation carries its
    steps' payoffs, whose sum is its total. ``noise_rng``: the generator of that noise
    (default ``rng``); apart from ``rng``, the trajectory is the same whatever the
    noise, so learners given the same sessions with and without noise compare seed
    for seed.
    """
    if not (math.isfinite(step_noise) and step_noise >= 0.0):
        raise InputError('step_noise', step_noise, 'must be a finite number >= 0')
    if presentations < 1:
        raise InputError('presentations', presentations, 'must be >= 1')
    if steps < 1:
        raise InputError('steps', steps, 'must be >= 1')
    if drift_model is not None:
        check_same_names('drift_model', drift_model.states, model, drift_model)
    op = ScriptedOperator(model.m, model.K, rng, strategies, epsilon)
    start = model.start if model.start is not None else np.full(model.m, 1.0 / model.m)
    state = int(rng.choice(model.m, p=start))
    out: List[Presentation] = []
    for q in range(presentations):
        truth = drift_model if (drift_model is not None and drift_at is not None and
                                q >= drift_at) else model
        op.new_presentation()
        chosen = teacher(out) if teacher is not None else None
        if chosen is not None:
            op.current = tuple(chosen)
        states, decisions, payoff = [state], [], 0.0
        paid: List[float] = []
        for _ in range(steps):
            k = op.decide(state)
            nxt = int(rng.choice(model.m, p=truth.P[k, state]))
            v = truth.R[k, state, nxt]
            if step_noise:
                v = v + step_noise * (noise_rng or rng).standard_normal()
            payoff += v
            paid.append(float(v))
            decisions.append(k)
            states.append(nxt)
            state = nxt
        out.append(Presentation(tuple(states), tuple(decisions), float(payoff),
                                step_payoffs=tuple(paid) if with_step_payoffs else None))
    return out
