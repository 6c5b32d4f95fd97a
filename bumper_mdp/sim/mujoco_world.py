"""
A physics world: a differential-drive base in MuJoCo, in the walls of a room file.

The base (:class:`BaseModel`) is a disc-shaped shell on two velocity-controlled wheels
and two casters, with mass, inertia and floor friction. The walls and obstacles of a
``config/rooms/*.yaml`` file are boxes standing on their segments. A contact of the
front half of the shell with a wall is a bump, its zone named as the room world names
it (``left_bumper``: 0..90 degrees to the left of the heading). The shell bounces off
a wall it hits, clear of it for a few milliseconds; as a real bumper's switch, the
bumper reads released only after ``BUMPER_RELEASE`` s clear, so a bounce is no new bump.

What the world reports as ``x``, ``y``, ``theta`` and ``v``, ``w`` is the odometry a
real base has: integrated from the wheel encoders, so wheel slip shows as drift. The
ground truth (the chassis' pose) is ``truth``, kept apart for benchmarks and the
coverage. Odometry starts at the true start pose, so the two agree until the wheels
slip.

It needs the ``mujoco`` package (imported when such a world is built).
"""

from dataclasses import dataclass
import math
from typing import Any, Optional, Tuple

import numpy as np

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.angles import wrap_angle
from bumper_mdp.sim.room import (
    BUMPERS, cast_scan, check_start, Coverage, jittered_start, Room)

#: Seconds the shell must be clear of the walls before the bumper reads released (the
#: bounces of a hit last up to 0.04 s).
BUMPER_RELEASE = 0.1


@dataclass(frozen=True)
class BaseModel:
    """The robot's build: sizes (m), masses (kg), friction, the wheel servo's gain."""

    radius: float = 0.17              # the shell's
    height: float = 0.08              # the shell's
    mass: float = 3.0                 # the chassis'
    wheel_radius: float = 0.036
    wheel_separation: float = 0.235   # between the two wheels' contact points
    wheel_mass: float = 0.1
    wheel_friction: float = 1.0       # sliding friction of the tyres on the floor
    wheel_gain: float = 1.0           # velocity servo gain (N m per rad/s)
    max_wheel_torque: float = 0.2     # N m: below what the tyres' grip takes
    max_acceleration: float = 1.0     # m/s^2 at each wheel: the motor controller's ramp
    caster_clearance: float = 0.002   # m: the casters steady the shell; the wheels carry it
    timestep: float = 0.002           # the physics step (s)


def _wall_boxes(room: Room, thickness: float = 0.02, height: float = 0.3) -> str:
    """MJCF geoms of the room's segments: one box per segment, its face on the line."""
    out = []
    for n, (a, b) in enumerate(room.segments):
        (ax, ay), (bx, by) = a, b
        length = math.hypot(bx - ax, by - ay)
        if length < 1e-9:
            continue
        yaw = math.atan2(by - ay, bx - ax)
        out.append(
            f'<geom name="wall{n}" type="box" size="{length / 2 + thickness / 2:.6f} '
            f'{thickness / 2:.6f} {height / 2:.6f}" pos="{(ax + bx) / 2:.6f} '
            f'{(ay + by) / 2:.6f} {height / 2:.6f}" euler="0 0 {yaw:.9f}" '
            f'contype="2" conaffinity="2" rgba="0.5 0.5 0.5 1"/>')
    return '\n      '.join(out)


def _wheels(base: BaseModel) -> str:
    """MJCF bodies of the two wheels, on hinges along y, ``wheel_separation`` apart."""
    return '\n      '.join(
        f'<body name="wheel_{side}" pos="0 {sign * base.wheel_separation / 2} 0">'
        f'<joint name="wheel_{side}" type="hinge" axis="0 1 0" damping="0.001"/>'
        f'<geom type="sphere" size="{base.wheel_radius}" mass="{base.wheel_mass}" '
        f'contype="1" conaffinity="1" condim="3" '
        f'friction="{base.wheel_friction} 0.005 0.0001"/></body>'
        for side, sign in (('left', 1), ('right', -1)))


def mjcf(room: Room, start: Tuple[float, float, float], base: BaseModel) -> str:
    """
    Return the MuJoCo model (MJCF text) of ``room`` with the base at ``start``.

    Contact bits: the floor with the wheels and casters (1), the walls with the shell
    (2), so the shell never drags on the floor and the wheels never touch a wall.
    """
    r, h, wr = base.radius, base.height, base.wheel_radius
    chassis_z = wr  # the wheel axles' height: the shell's centre rides on them
    caster_r = 0.015
    caster_z = -(chassis_z - caster_r) + base.caster_clearance
    x, y, th = start
    return f"""
<mujoco model="bumper_mdp_base">
  <compiler angle="radian"/>
  <option timestep="{base.timestep}" integrator="implicitfast" cone="elliptic"
          noslip_iterations="4"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="1"
          friction="{base.wheel_friction} 0.005 0.0001"/>
      {_wall_boxes(room)}
    <body name="base" pos="{x} {y} {chassis_z + 0.001}" euler="0 0 {th}">
      <freejoint name="base"/>
      <geom name="shell" type="cylinder" size="{r} {h / 2}" pos="0 0 {h / 2}"
            mass="{base.mass}" contype="2" conaffinity="2" friction="0.3 0.005 0.0001"/>
      <geom name="caster_front" type="sphere" size="{caster_r}" pos="{0.7 * r} 0 {caster_z}"
            mass="0.01" contype="1" conaffinity="1" condim="1" priority="1"/>
      <geom name="caster_back" type="sphere" size="{caster_r}" pos="{-0.7 * r} 0 {caster_z}"
            mass="0.01" contype="1" conaffinity="1" condim="1" priority="1"/>
      {_wheels(base)}
    </body>
  </worldbody>
  <actuator>
    <velocity name="left" joint="wheel_left" kv="{base.wheel_gain}"
              forcerange="{-base.max_wheel_torque} {base.max_wheel_torque}" forcelimited="true"/>
    <velocity name="right" joint="wheel_right" kv="{base.wheel_gain}"
              forcerange="{-base.max_wheel_torque} {base.max_wheel_torque}" forcelimited="true"/>
  </actuator>
</mujoco>
"""


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as err:
        raise InputError('world', 'mujoco', f'needs the mujoco package ({err}): '
                         'pip install mujoco') from None
    return mujoco


class MujocoWorld:
    """A :class:`bumper_mdp.sim.World` simulated by MuJoCo; see the module docstring."""

    def __init__(self, room: Room, rng: np.random.Generator, radius: float = 0.17,
                 base: Optional[BaseModel] = None, start_jitter: float = 0.1,
                 heading_jitter: float = 0.3) -> None:
        self.mj = _mujoco()
        self.base = base or BaseModel(radius=radius)
        self.room, self.radius = room, float(self.base.radius)
        x, y, th = jittered_start(room, rng, self.radius, start_jitter, heading_jitter)
        self._build((x, y, th))
        self.coverage = Coverage(room.bounds, self.radius)
        self.coverage.sweep(x, y)

    def _build(self, start: Tuple[float, float, float]) -> None:
        mj = self.mj
        self.model = mj.MjModel.from_xml_string(mjcf(self.room, start, self.base))
        self.data = mj.MjData(self.model)
        mj.mj_forward(self.model, self.data)
        self._shell = mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_GEOM, 'shell')
        self._walls = {mj.mj_name2id(self.model, mj.mjtObj.mjOBJ_GEOM, f'wall{n}')
                       for n in range(len(self.room.segments))} - {-1}
        self._wheels = [self.model.jnt_qposadr[mj.mj_name2id(
            self.model, mj.mjtObj.mjOBJ_JOINT, name)] for name in ('wheel_left', 'wheel_right')]
        self._encoders = [float(self.data.qpos[a]) for a in self._wheels]
        self.x, self.y, self.theta = (float(s) for s in start)  # odometry, from the encoders
        self.v = self.w = 0.0
        self.in_contact = False
        self._clear = 0.0  # s the shell has been clear of the walls while pressed
        self.zone: Optional[str] = None

    # -- what the World protocol asks ------------------------------------------------------
    @property
    def truth(self) -> Tuple[float, float, float]:
        """Return the chassis' true pose ``(x, y, theta)`` in the room."""
        qpos = self.data.qpos
        w, x, y, z = qpos[3:7]
        yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        return float(qpos[0]), float(qpos[1]), yaw

    @property
    def covered_area(self) -> float:
        """Return the area the shell swept so far, m^2 (from the true pose)."""
        return self.coverage.area

    @property
    def walls(self) -> Any:
        """Return the wall and obstacle segments, shape (s, 2, 2) (m, the room's frame)."""
        return self.room.segments

    def command(self, v: float, w: float) -> None:
        """Note a command as it arrives (the wheels take it at the next step)."""

    def scan(self, rays: int = 360, range_min: float = 0.12,
             range_max: float = 3.5) -> np.ndarray:
        """Cast a laser scan from the shell's true centre (see ``room.cast_scan``)."""
        x, y, th = self.truth
        return cast_scan(self.room.segments, x, y, th, rays, range_min, range_max)

    def step(self, v: float, w: float, dt: float) -> Optional[str]:
        """Run the physics for ``dt`` s with the wheels at ``(v, w)``; return a new bump."""
        mj, base = self.mj, self.base
        half = base.wheel_separation / 2
        target = ((v - w * half) / base.wheel_radius, (v + w * half) / base.wheel_radius)
        fired = None
        n = max(1, int(round(dt / self.model.opt.timestep)))
        ramp = base.max_acceleration / base.wheel_radius * dt / n  # rad/s per physics step
        for _ in range(n):
            for side in (0, 1):  # the motor controller ramps each wheel to its target
                now = self.data.ctrl[side]
                self.data.ctrl[side] = now + min(max(target[side] - now, -ramp), ramp)
            mj.mj_step(self.model, self.data)
            zone = self._contact_zone()
            if zone is None:
                self._clear += self.model.opt.timestep
                if self._clear >= BUMPER_RELEASE:
                    self.in_contact, self.zone = False, None
                continue
            if not self.in_contact:
                fired = zone
            self.in_contact, self.zone, self._clear = True, zone, 0.0
        self._odometry(dt)
        tx, ty, _ = self.truth
        self.coverage.sweep(tx, ty)
        return fired

    def switch(self, room: Room) -> None:
        """Change the walls: the base stays where it is (at the start if it no longer fits)."""
        x, y, th = self.truth
        if not room.contains(x, y) or room.nearest(x, y)[0] <= self.radius:
            check_start(room, self.radius)
            x, y, th = room.start
        odom = (self.x, self.y, self.theta)
        self.room = room
        self._build((x, y, th))
        self.x, self.y, self.theta = odom  # the odometry does not know the world changed

    # -- inside ---------------------------------------------------------------------------
    def _contact_zone(self) -> Optional[str]:
        """Return the bumper zone of the shell's contact with a wall (front half only)."""
        data = self.data
        if data.ncon == 0:
            return None
        geom = data.contact.geom  # (ncon, 2), read as arrays: a struct per contact is slow
        shell = (geom == self._shell).any(axis=1)
        if not shell.any():
            return None
        x, y, th = self.truth
        for (g1, g2), pos in zip(geom[shell], data.contact.pos[shell]):
            if (int(g2) if int(g1) == self._shell else int(g1)) not in self._walls:
                continue
            a = wrap_angle(math.atan2(pos[1] - y, pos[0] - x) - th)
            if abs(a) <= math.pi / 2:
                return BUMPERS[0] if a >= 0 else BUMPERS[1]
        return None

    def _odometry(self, dt: float) -> None:
        """Integrate the wheel encoders into the odometry pose and twist (midpoint rule)."""
        base = self.base
        now = [float(self.data.qpos[a]) for a in self._wheels]
        dl, dr = ((b - a) * base.wheel_radius for a, b in zip(self._encoders, now))
        self._encoders = now
        ds, dth = (dl + dr) / 2, (dr - dl) / base.wheel_separation
        mid = self.theta + dth / 2
        self.x += ds * math.cos(mid)
        self.y += ds * math.sin(mid)
        self.theta = wrap_angle(self.theta + dth)
        self.v, self.w = (ds / dt, dth / dt) if dt > 0 else (0.0, 0.0)
