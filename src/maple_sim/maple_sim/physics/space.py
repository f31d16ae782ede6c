"""One episode's rigid-body world: a pymunk Space with the arena walls and the e-puck bodies.

Each e-puck is a dynamic disc towed by a kinematic control body through a pivot joint and a
gear joint whose forces are capped (max force 1.5, max torque 1.5, the reference's), as the
reference's dynamics2d differential steering does: the wheels set the control body's
velocity once per control step, and collisions with walls and peers are what hold a robot
back. A control step sets the control bodies' velocities, runs the sub-steps and reads the
e-pucks' poses, each through Chipmunk's own functions, called from compiled code
(`physics.native`).
An episode owns its Space, so its result never depends on the batch it runs in.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
import pymunk

from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_sim.arena.geometry import Arena, WallBox
from maple_sim.physics import native
from maple_sim.physics.chipmunk import ChipmunkSettings, REFERENCE_CHIPMUNK
from maple_sim.physics.epuck import (
    body_velocity,
    EPUCK_ELASTICITY,
    EPUCK_FRICTION,
    EPUCK_MASS_KG,
    EPUCK_MAX_FORCE_N,
    EPUCK_MAX_TORQUE_N_M,
    epuck_moment_of_inertia,
    EPUCK_RADIUS_M,
    WALL_ELASTICITY,
    WALL_FRICTION,
)
from maple_sim.poses import RobotPoses

DEFAULT_SUBSTEPS = 10
"""Physics sub-steps per 0.1 s control step (the reference's 10 dynamics2d iterations)."""


class EpisodeSpace:
    """The physics of one episode: walls, N e-puck bodies and their steering.

    The e-pucks' poses are read from the Space whenever they are asked for, so they are
    current however the bodies moved (by this class, by `physics.batch.SpaceBatch`, which
    steps many episodes' spaces at once, or by hand).

    Args:
        arena: the walls.
        position_m: (N, 2) float64 initial centres, metres.
        yaw_rad: (N,) float64 initial headings, radians.
        substeps: physics steps per control step, >= 1.
        chipmunk: the Space's solver iterations, collision slop and spatial index (the
            reference's, which are pymunk's defaults, unless told otherwise).

    Raises:
        ValueError: on mismatched shapes or a sub-step count below 1.
        TypeError: on `chipmunk` that is not a `ChipmunkSettings`.
    """

    def __init__(self, arena: Arena, position_m: NDArray[np.float64],
                 yaw_rad: NDArray[np.float64], substeps: int = DEFAULT_SUBSTEPS,
                 chipmunk: ChipmunkSettings = REFERENCE_CHIPMUNK) -> None:
        position_m = np.asarray(position_m, dtype=np.float64)
        if position_m.ndim != 2 or position_m.shape[1] != 2 or \
                np.shape(yaw_rad) != position_m.shape[:1]:
            raise ValueError(f'expected positions (N, 2) and yaws (N,), got '
                             f'{position_m.shape} and {np.shape(yaw_rad)}')
        if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
            raise ValueError(f'substeps must be an integer >= 1, got {substeps!r}')
        if not isinstance(chipmunk, ChipmunkSettings):
            raise TypeError(f'chipmunk must be a ChipmunkSettings, got {chipmunk!r}')
        self.substeps = int(substeps)
        self.chipmunk = chipmunk
        self.space = pymunk.Space()
        chipmunk.configure(self.space)
        for box in arena.wall_boxes():
            self.space.add(wall_shape(self.space.static_body, box))
        self.robots = [add_robot(self.space, p, float(a)) for p, a in zip(
            position_m, np.asarray(yaw_rad, dtype=np.float64), strict=True)]
        self._records = BodyRecords((self.space,), (self.robots,))

    @property
    def num_robots(self) -> int:
        """The number of e-pucks N."""
        return len(self.robots)

    def poses(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return (N, 2) float64 centres in metres and (N,) float64 yaws in [-pi, pi)."""
        position, yaw = self.pose_arrays()
        return position.copy(), yaw.copy()

    def pose_arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the poses as `poses` does, as read-only arrays of a fresh read."""
        self._records.read()
        return self._records.position_m[0], self._records.yaw_rad[0]

    def robot_poses(self) -> RobotPoses:
        """Return the poses as a batch of one episode, (1, N, 2) and (1, N)."""
        position, yaw = self.pose_arrays()
        return RobotPoses(position_m=position[None], yaw_rad=yaw[None])

    def step(self, wheel_speeds_m_s: NDArray[np.float64]) -> None:
        """Advance one control step (0.1 s) with the given wheel speeds.

        Args:
            wheel_speeds_m_s: (N, 2) float64 [left, right] speeds in m/s, noise already
                applied; they set each control body's velocity for the whole step.

        Raises:
            ValueError: on speeds that are not shaped (N, 2).
        """
        speeds = np.asarray(wheel_speeds_m_s, dtype=np.float64)
        if speeds.shape != (self.num_robots, 2):
            raise ValueError(f'expected wheel speeds ({self.num_robots}, 2), got {speeds.shape}')
        self.drive(*body_velocity(speeds, self.pose_arrays()[1]))

    def drive(self, linear_m_s: NDArray[np.float64], angular_rad_s: NDArray[np.float64]
              ) -> None:
        """Advance one control step (0.1 s) with the control bodies' velocities given.

        `step` is `drive(*body_velocity(wheel_speeds, yaw))` with the current yaws.

        Args:
            linear_m_s: (N, 2) float64 arena-frame velocities of the control bodies, m/s.
            angular_rad_s: (N,) float64 angular velocities of the control bodies, rad/s.
        """
        self._records.drive(linear_m_s[None], angular_rad_s[None], self.substeps)


class BodyRecords:
    """The e-puck bodies of K episode spaces as last read, driven and read in one call.

    Holds each space's and each body's Chipmunk address; a control step of the K spaces
    (velocity write, sub-steps, read) is one compiled call whatever K is
    (`physics.native`), so its cost beyond Chipmunk's stepping is a few numpy calls per
    batch step. The Python objects (`EpisodeSpace.robots`) keep the bodies alive.

    Args:
        spaces: the K Spaces.
        robots: (K,) each Space's N (e-puck body, control body) pairs.
    """

    def __init__(self, spaces: tuple[pymunk.Space, ...],
                 robots: tuple[list[tuple[pymunk.Body, pymunk.Body]], ...]) -> None:
        self._spaces = np.array([native.address_of(space._space) for space in spaces],
                                dtype=np.uint64)
        self._bodies, self._controls = (
            np.array([[native.address_of(pair[which]._body) for pair in episode]
                      for episode in robots], dtype=np.uint64).reshape(len(spaces), -1)
            for which in (0, 1))
        self.position_m = self.yaw_rad = np.zeros((len(spaces), 0))

    def read(self) -> None:
        """Read every e-puck's position and angle; set position_m and yaw_rad.

        position_m is (K, N, 2) float64 metres and yaw_rad (K, N) float64 in [-pi, pi), both
        read-only and replaced (never changed) by the next read.
        """
        self._keep(*native.read(self._spaces, self._bodies))

    def drive(self, linear: NDArray[np.float64], angular: NDArray[np.float64], substeps: int
              ) -> None:
        """Step every space one control step with its control bodies' velocities, then read.

        Args:
            linear: (K, N, 2) float64 arena-frame velocities of the control bodies, m/s.
            angular: (K, N) float64 angular velocities of the control bodies, rad/s.
            substeps: Chipmunk steps of CONTROL_PERIOD_S / substeps seconds each.
        """
        self._keep(*native.drive(self._spaces, self._controls, self._bodies, linear, angular,
                                 substeps, CONTROL_PERIOD_S / substeps))

    def _keep(self, position: NDArray[np.float64], angle: NDArray[np.float64]) -> None:
        """Keep a read's centres and its angles wrapped into [-pi, pi), read-only."""
        yaw = np.remainder(angle + np.pi, 2.0 * np.pi) - np.pi
        position.setflags(write=False)
        yaw.setflags(write=False)
        self.position_m, self.yaw_rad = position, yaw


def wall_shape(static_body: pymunk.Body, box: WallBox) -> pymunk.Poly:
    """Return the wall as a static box: thickness along its yaw, length across it.

    Args:
        static_body: the Space's static body the shape is attached to.
        box: the wall, metres and radians in the arena frame.

    Returns:
        The shape, with the walls' friction and elasticity, not yet added to a Space.
    """
    half = np.array([box.thickness_m, box.length_m]) / 2.0
    corners = np.array([[-1, -1], [-1, 1], [1, 1], [1, -1]]) * half
    cos, sin = np.cos(box.yaw_rad), np.sin(box.yaw_rad)
    rotated = corners @ np.array([[cos, sin], [-sin, cos]]) + np.asarray(box.center_m)
    shape = pymunk.Poly(static_body, [tuple(map(float, p)) for p in rotated])
    shape.friction, shape.elasticity = WALL_FRICTION, WALL_ELASTICITY
    return shape


def add_robot(space: pymunk.Space, position_m: NDArray[np.float64], yaw_rad: float
              ) -> tuple[pymunk.Body, pymunk.Body]:
    """Add one e-puck and its steering to a Space, as `EpisodeSpace` builds each robot.

    Args:
        space: the Space to add the bodies, shape and joints to.
        position_m: (2,) float64 centre, metres.
        yaw_rad: heading, radians.

    Returns:
        (body, control body): the dynamic disc and the kinematic body that tows it.
    """
    body = pymunk.Body(EPUCK_MASS_KG, epuck_moment_of_inertia())
    body.position = float(position_m[0]), float(position_m[1])
    body.angle = yaw_rad
    disc = pymunk.Circle(body, EPUCK_RADIUS_M)
    disc.friction, disc.elasticity = EPUCK_FRICTION, EPUCK_ELASTICITY
    control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    control.position, control.angle = body.position, yaw_rad
    pivot = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
    gear = pymunk.GearJoint(control, body, 0.0, 1.0)
    pivot.max_bias, pivot.max_force = 0.0, EPUCK_MAX_FORCE_N
    gear.max_bias, gear.max_force = 0.0, EPUCK_MAX_TORQUE_N_M
    space.add(body, disc, control, pivot, gear)
    return body, control
