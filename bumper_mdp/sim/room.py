"""
A 2-D room with polygon walls and obstacles, and a differential-drive disc robot.

The robot has two front bumper zones (left: contact 0..90 degrees to the left of
the heading, right: 0..90 degrees to the right). It stops on contact, and a move
into a wall is refused, so it never passes through one. Coverage is the area of
grid cells the disc has swept.
"""

from dataclasses import dataclass, field
import math
import os
from typing import Any, List, Optional, Tuple

import numpy as np

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.files import read_yaml

BUMPERS = ('left_bumper', 'right_bumper')


@dataclass
class Room:
    """Walls as line segments; ``outline`` and ``obstacles`` as polygons for display."""

    name: str
    outline: np.ndarray
    obstacles: List[np.ndarray]
    start: Tuple[float, float, float]
    segments: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        segs: List[Tuple[Any, Any]] = []
        for poly in [self.outline] + list(self.obstacles):
            segs += [(poly[n], poly[(n + 1) % len(poly)]) for n in range(len(poly))]
        self.segments = np.array(segs, float).reshape(-1, 2, 2)

    @property
    def bounds(self) -> Tuple[float, float, float, float]:
        """Return ``(xmin, ymin, xmax, ymax)`` of the outline."""
        (x0, y0), (x1, y1) = self.outline.min(axis=0), self.outline.max(axis=0)
        return float(x0), float(y0), float(x1), float(y1)

    def nearest(self, x: float, y: float) -> Tuple[float, float, float]:
        """Return ``(distance, contact x, contact y)`` of the nearest wall point."""
        a, b = self.segments[:, 0], self.segments[:, 1]
        ab = b - a
        p = np.array([x, y])
        t = np.clip(np.einsum('ij,ij->i', p - a, ab) / np.einsum('ij,ij->i', ab, ab), 0, 1)
        c = a + t[:, None] * ab
        d = np.hypot(*(c - p).T)
        n = int(np.argmin(d))
        return float(d[n]), float(c[n, 0]), float(c[n, 1])

    def contains(self, x: float, y: float) -> bool:
        """Whether a point is inside the outline and outside every obstacle."""
        def inside(poly: np.ndarray) -> bool:
            xs, ys = poly[:, 0], poly[:, 1]
            xj, yj = np.roll(xs, 1), np.roll(ys, 1)
            cross = ((ys > y) != (yj > y)) & \
                (x < (xj - xs) * (y - ys) / np.where(yj == ys, 1e-12, yj - ys) + xs)
            return bool(np.count_nonzero(cross) % 2)
        return inside(self.outline) and not any(inside(o) for o in self.obstacles)


def _polygon(field_name: str, value: Any) -> np.ndarray:
    try:
        poly = np.array(value, float)
    except (TypeError, ValueError):
        raise InputError(field_name, value, 'must be a list of [x, y] points') from None
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3 or not np.isfinite(poly).all():
        raise InputError(field_name, value, 'must be at least 3 finite [x, y] points')
    return poly


def room_from_dict(data: Any, name: str = 'room') -> Room:
    """Build a room from its YAML layout; InputError naming the field."""
    if not isinstance(data, dict):
        raise InputError('room', data, 'must be a mapping with walls and start')
    outline = _polygon('walls', data.get('walls'))
    given = data.get('obstacles') or []
    if not isinstance(given, list):
        raise InputError('obstacles', given, 'must be a list of polygons')
    obstacles = [_polygon(f'obstacles[{n}]', o) for n, o in enumerate(given)]
    start = data.get('start')
    if not (isinstance(start, list) and len(start) == 3 and all(
            isinstance(s, (int, float)) and not isinstance(s, bool) and math.isfinite(s)
            for s in start)):
        raise InputError('start', start, 'must be [x, y, heading], three finite numbers')
    label = data.get('name', name)
    if not isinstance(label, str):
        raise InputError('name', label, 'must be a string')
    room = Room(label, outline, obstacles, (float(start[0]), float(start[1]), float(start[2])))
    if not room.contains(room.start[0], room.start[1]):
        raise InputError('start', start, 'must be inside the room, outside the obstacles')
    return room


def load_room(path: 'os.PathLike[str] | str') -> Room:
    """Load a room YAML file (see config/rooms)."""
    return room_from_dict(read_yaml(path, 'room_file'), name=str(path))


class Coverage:
    """Grid of swept cells; ``area`` in square metres."""

    def __init__(self, bounds: Tuple[float, float, float, float], radius: float,
                 cell: float = 0.05) -> None:
        self.x0, self.y0, x1, y1 = bounds
        self.cell = cell
        self.grid = np.zeros((int(math.ceil((y1 - self.y0) / cell)) + 1,
                              int(math.ceil((x1 - self.x0) / cell)) + 1), bool)
        r = int(math.ceil(radius / cell))
        oy, ox = np.mgrid[-r:r + 1, -r:r + 1]
        keep = np.hypot(ox, oy) * cell <= radius
        self.offsets = (oy[keep], ox[keep])

    def sweep(self, x: float, y: float) -> float:
        """Mark the cells under a disc centred at (x, y); returns newly covered m^2."""
        cy = int(round((y - self.y0) / self.cell)) + self.offsets[0]
        cx = int(round((x - self.x0) / self.cell)) + self.offsets[1]
        ok = (cy >= 0) & (cy < self.grid.shape[0]) & (cx >= 0) & (cx < self.grid.shape[1])
        cy, cx = cy[ok], cx[ok]
        new = int(np.count_nonzero(~self.grid[cy, cx]))
        self.grid[cy, cx] = True
        return new * self.cell ** 2

    @property
    def area(self) -> float:
        """Return the covered area in m^2."""
        return float(np.count_nonzero(self.grid)) * self.cell ** 2


def check_start(room: Room, radius: float) -> None:
    """Refuse a room whose start leaves no room for a robot of ``radius``."""
    if room.nearest(room.start[0], room.start[1])[0] <= radius:
        raise InputError('start', room.start, 'robot does not fit there')


def cast_scan(segments: np.ndarray, x: float, y: float, theta: float, rays: int = 360,
              range_min: float = 0.12, range_max: float = 3.5) -> np.ndarray:
    """
    Cast a laser scan from ``(x, y)``, heading ``theta``, against wall ``segments``.

    Returns the ranges (m) of ``rays`` beams from bearing 0 (straight ahead)
    counter-clockwise in steps of 2 pi / rays (REP 103, as a TurtleBot 3's LDS); a
    beam that hits nothing within ``range_max`` reads +inf, one whose hit is nearer
    than ``range_min`` -inf (REP 117).
    """
    bearing = theta + 2 * math.pi * np.arange(rays) / rays
    d = np.stack([np.cos(bearing), np.sin(bearing)], axis=1)          # (n, 2)
    a, b = segments[:, 0], segments[:, 1]                              # (s, 2)
    e = b - a
    p = np.array([x, y])
    cross = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # (n, s)
    ap = a - p
    with np.errstate(divide='ignore', invalid='ignore'):
        t = (ap[None, :, 0] * e[None, :, 1] - ap[None, :, 1] * e[None, :, 0]) / cross
        u = (ap[None, :, 0] * d[:, None, 1] - ap[None, :, 1] * d[:, None, 0]) / cross
    hit = (np.abs(cross) > 1e-12) & (t >= 0) & (u >= 0) & (u <= 1)
    r = np.where(hit, t, np.inf).min(axis=1)
    out: np.ndarray = np.where(r > range_max, np.inf, np.where(r < range_min, -np.inf, r))
    return out


def jittered_start(room: Room, rng: np.random.Generator, radius: float,
                   start_jitter: float = 0.1,
                   heading_jitter: float = 0.3) -> Tuple[float, float, float]:
    """
    Return a seeded start ``(x, y, heading)``: a little jitter around the room's start.

    A position where a robot of ``radius`` does not fit is drawn again (100 times at
    most, then the room's own start); InputError if the robot does not fit there.
    """
    x, y, th = room.start
    for _ in range(100):
        px = x + float(rng.uniform(-start_jitter, start_jitter))
        py = y + float(rng.uniform(-start_jitter, start_jitter))
        if room.contains(px, py) and room.nearest(px, py)[0] > radius:
            x, y = px, py
            break
    heading = th + float(rng.uniform(-heading_jitter, heading_jitter))
    if room.nearest(x, y)[0] <= radius:
        raise InputError('start', room.start, 'robot does not fit there')
    return x, y, heading


class RoomWorld:
    """A :class:`bumper_mdp.sim.World`: a diff-drive disc robot in a polygon room."""

    def __init__(self, room: Room, rng: np.random.Generator, radius: float = 0.17,
                 start_jitter: float = 0.1, heading_jitter: float = 0.3) -> None:
        self.room, self.radius = room, float(radius)
        self.x, self.y, self.theta = jittered_start(room, rng, self.radius, start_jitter,
                                                    heading_jitter)
        self.coverage = Coverage(room.bounds, self.radius)
        self.coverage.sweep(self.x, self.y)
        self.in_contact = False
        self.v = self.w = 0.0  # what the wheels actually do after contact handling

    @property
    def covered_area(self) -> float:
        """Return the area swept so far, m^2."""
        return self.coverage.area

    @property
    def walls(self) -> np.ndarray:
        """Return the wall and obstacle segments now, shape (s, 2, 2) (m, odom frame)."""
        return self.room.segments

    def scan(self, rays: int = 360, range_min: float = 0.12,
             range_max: float = 3.5) -> np.ndarray:
        """Cast a laser scan from the robot's centre (see :func:`cast_scan`)."""
        return cast_scan(self.room.segments, self.x, self.y, self.theta, rays, range_min,
                         range_max)

    def switch(self, room: Room) -> None:
        """
        Change the world: furniture moved (the coverage grid stays the old room's).

        A robot that no longer fits where it is (the new furniture stands there) is
        put at the new room's start.
        """
        if not room.contains(self.x, self.y) or room.nearest(self.x, self.y)[0] <= self.radius:
            check_start(room, self.radius)  # before anything changes
            self.x, self.y, self.theta = (float(v) for v in room.start)
        self.room = room
        self.in_contact = False

    def command(self, v: float, w: float) -> None:
        """Note a command as it arrives (the room needs nothing more than ``step``)."""

    def bumper_of(self, cx: float, cy: float) -> Optional[str]:
        """Bumper zone hit by a contact at (cx, cy), or None if behind the robot."""
        a = math.atan2(cy - self.y, cx - self.x) - self.theta
        a = (a + math.pi) % (2 * math.pi) - math.pi
        if abs(a) > math.pi / 2:
            return None
        return BUMPERS[0] if a >= 0 else BUMPERS[1]

    def step(self, v: float, w: float, dt: float) -> Optional[str]:
        """Drive at (v, w) for dt s; returns the bumper that newly fired, or None."""
        fired: Optional[str] = None
        n = max(1, int(math.ceil(max(abs(v) * dt / 0.01, abs(w) * dt / 0.05))))
        h = dt / n
        self.v, self.w = v, w
        for _ in range(n):
            th = self.theta + 0.5 * w * h
            nx, ny = self.x + v * h * math.cos(th), self.y + v * h * math.sin(th)
            d, cx, cy = self.room.nearest(nx, ny)
            if d < self.radius:
                zone = self.bumper_of(cx, cy)
                if zone is not None and not self.in_contact:
                    fired = zone
                self.in_contact = zone is not None
                self.theta = (self.theta + w * h + math.pi) % (2 * math.pi) - math.pi
                self.v = 0.0
                if zone is not None:
                    break  # stop on contact
                continue
            self.in_contact = False
            self.x, self.y = nx, ny
            self.theta = (self.theta + w * h + math.pi) % (2 * math.pi) - math.pi
            self.coverage.sweep(self.x, self.y)
        return fired
