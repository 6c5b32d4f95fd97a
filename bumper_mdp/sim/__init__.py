"""The simulated worlds behind ``base_sim``: a room, or an abstract Markov chain (no ROS)."""

from typing import Any, Optional, Protocol


class World(Protocol):
    """
    What ``base_sim`` drives: every world has this interface (docs/extending.md).

    Pose ``x``, ``y`` (m) and ``theta`` (rad, REP 103: x forward, counter-clockwise
    positive) in the odometry frame; ``v``, ``w`` the twist the wheels actually do.
    """

    x: float
    y: float
    theta: float
    v: float
    w: float

    @property
    def in_contact(self) -> bool:
        """Whether a bumper is pressed."""

    @property
    def covered_area(self) -> float:
        """Return the area swept so far, m^2."""

    @property
    def walls(self) -> Any:
        """Return the segments a display draws, shape (s, 2, 2) (none: a Markov world)."""

    def command(self, v: float, w: float) -> None:
        """Note a velocity command as it arrives."""

    def step(self, v: float, w: float, dt: float) -> Optional[str]:
        """Drive at ``(v, w)`` for ``dt`` s; return the bumper zone that newly fired."""

    def switch(self, new: Any) -> None:
        """Change the world while running: a new model, a room with furniture moved."""


class ScanningWorld(World, Protocol):
    """A world with walls a simulated lidar sees: its kind ``scans`` (the room, physics)."""

    def scan(self, rays: int, range_min: float, range_max: float) -> Any:
        """Return the ranges of ``rays`` beams, counter-clockwise from ahead (m)."""
