"""The simulated worlds behind ``base_sim``: a room, or an abstract Markov chain (no ROS)."""

from typing import Optional, Protocol


class World(Protocol):
    """
    What ``base_sim`` drives: both worlds have this interface.

    Pose ``x``, ``y`` (m) and ``theta`` (rad, REP 103: x forward, counter-clockwise
    positive) in the odometry frame; ``v``, ``w`` the twist the wheels actually do;
    ``in_contact`` while a bumper is pressed; ``covered_area`` the m^2 swept so far.
    """

    x: float
    y: float
    theta: float
    v: float
    w: float
    in_contact: bool
    covered_area: float

    def command(self, v: float, w: float) -> None:
        """Note a velocity command as it arrives."""

    def step(self, v: float, w: float, dt: float) -> Optional[str]:
        """Drive at ``(v, w)`` for ``dt`` s; return the bumper zone that newly fired."""

    def switch(self, new) -> None:
        """Change the world while running: a new model, a room with furniture moved."""
