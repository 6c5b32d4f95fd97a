"""
An abstract world driven by a controlled Markov chain (e.g. the paper's Table 1).

The robot's reaction to a bump is classified into a decision ``k`` by its heading
change; the next bump's state ``j`` is drawn from ``P[k, i]``, and the step's payoff
``R[k, i, j]`` shows up as forward travel: when the robot drives forward again, its
odometry advances by ``R[k, i, j] * metres_per_payoff`` in one step, as if it had
driven that far, and the next bump (in state ``j``) fires at the end of that step.
Motion otherwise integrates the commanded twist, so odometry looks like a robot's.
"""

import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from bumper_mdp.mdp.angles import wrap_angle
from bumper_mdp.mdp.model import check_same_names, ControlledMarkovChain
from bumper_mdp.robot.reactions import classify_turn


class MarkovWorld:
    """A :class:`bumper_mdp.sim.World` whose bumps follow a controlled Markov chain."""

    def __init__(self, model: ControlledMarkovChain, turn_angles: Sequence[float],
                 rng: np.random.Generator, metres_per_payoff: float = 1.0,
                 width: float = 0.34, start_distance: float = 0.5) -> None:
        self.model, self.rng = model, rng
        self.turn_angles: List[float] = list(turn_angles)
        self.metres_per_payoff = float(metres_per_payoff)
        self.width = float(width)
        self.x = self.y = self.theta = 0.0
        self.v = self.w = 0.0
        self.covered_area = 0.0                 # m^2 swept by the forward legs
        start = model.start if model.start is not None else np.full(model.m, 1 / model.m)
        self.state: Optional[int] = None       # state of the pending bump, 0-based
        self.next_state = int(rng.choice(model.m, p=start))
        self.to_travel = float(start_distance)  # metres until the first bump fires
        self.bump_heading = 0.0
        self.reacting = False                   # the reaction to the pending bump began
        #: (i, k, j, payoff) of the last step
        self.last_step: Optional[Tuple[int, int, int, float]] = None

    def switch(self, model: ControlledMarkovChain) -> None:
        """Change the world: transitions and payoffs follow ``model`` from the next bump."""
        check_same_names('drift_file', model.states, self.model, model)
        self.model = model

    @property
    def walls(self) -> np.ndarray:
        """Return no walls: the chain's bumps touch none (shape (0, 2, 2))."""
        return np.empty((0, 2, 2))

    @property
    def in_contact(self) -> bool:
        """Whether the robot is held at a bump, waiting for its reaction."""
        return self.state is not None

    def _advance(self, d: float) -> None:
        self.x += d * math.cos(self.theta)
        self.y += d * math.sin(self.theta)
        if d > 0:
            self.covered_area += d * self.width

    def command(self, v: float, w: float) -> None:
        """
        Note a command as it arrives.

        A reaction has begun even if all its commands fall between two steps;
        otherwise the robot would wait at the obstacle for ever.
        """
        if self.state is not None and (v < 0.0 or w != 0.0):
            self.reacting = True

    def _bump(self, j: int) -> str:
        """Stop against the obstacle of state ``j``; returns its name."""
        self.state, self.bump_heading = j, self.theta
        self.reacting = False
        self.v = 0.0
        return self.model.states[j]

    def step(self, v: float, w: float, dt: float) -> Optional[str]:
        """Drive at (v, w) for dt s; returns the state name of a new bump, or None."""
        self.v, self.w = v, w
        if self.state is not None:
            if v <= 0.0:  # the reaction: back up and turn
                self.reacting = self.reacting or v < 0.0 or w != 0.0
                self.theta = wrap_angle(self.theta + w * dt)
                self._advance(v * dt)
                return None
            if not self.reacting:  # still pushing against the obstacle: blocked
                self.v = 0.0
                return None
            # driving forward again ends the reaction: classify it, draw the next bump
            i = self.state
            k = classify_turn(wrap_angle(self.theta - self.bump_heading), self.turn_angles)
            j = int(self.rng.choice(self.model.m, p=self.model.P[k, i]))
            payoff = float(self.model.R[k, i, j])
            self.last_step = (i, k, j, payoff)
            self._advance(payoff * self.metres_per_payoff)  # the whole leg, at once,
            return self._bump(j)  # and at its end the next bump, in the same step
        self.theta = wrap_angle(self.theta + w * dt)
        d = v * dt
        if d > 0 and d >= self.to_travel:
            self._advance(self.to_travel)
            return self._bump(self.next_state)
        self._advance(d)
        if d > 0:
            self.to_travel -= d
        return None
