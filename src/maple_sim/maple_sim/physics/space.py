"""One episode's rigid-body world: a pymunk Space with the arena walls and the e-puck bodies.

Each e-puck is a dynamic disc towed by a kinematic control body through a pivot joint and a
gear joint whose forces are capped (facts section e: max force 1.5, max torque 1.5), as the
reference's dynamics2d differential steering does: the wheels set the control body's
velocity once per control step, and collisions with walls and peers are what hold a robot
back. Bodies are read and written with `pymunk.batch`, mapped by body id, since its rows
come in Chipmunk's order and include the static body (ros2-pypi-notes, pymunk section):
one read after each step and one write before it.
An episode owns its Space, so its result never depends on the batch it runs in.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
import pymunk
from pymunk._chipmunk import lib as chipmunk
import pymunk.batch

from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_sim.arena.geometry import Arena, WallBox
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

_Fields = pymunk.batch.BodyFields
_STATE_FIELDS = (_Fields.BODY_ID | _Fields.ANGLE | _Fields.POSITION | _Fields.VELOCITY
                 | _Fields.ANGULAR_VELOCITY)
_VELOCITY_FIELDS = _Fields.VELOCITY | _Fields.ANGULAR_VELOCITY


class EpisodeSpace:
    """The physics of one episode: walls, N e-puck bodies and their steering.

    Bodies are read with one `pymunk.batch` call at most once per step, when `poses` or the
    next step first needs them, and that read serves both, so a step costs one read and one
    write. Move bodies only through this class (or call `refresh` after touching them
    yourself). `physics.batch.SpaceBatch` reads and writes many episodes' spaces at once.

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
        robot_ids, control_ids = self.robot_ids()
        self._records = BodyRecords((self.space,), robot_ids[None], control_ids[None])
        self._fresh = False

    @property
    def num_robots(self) -> int:
        """The number of e-pucks N."""
        return len(self.robots)

    def robot_ids(self) -> tuple[NDArray[np.uintp], NDArray[np.uintp]]:
        """Return the (N,) body ids of the e-pucks and the (N,) ids of their control bodies."""
        return (np.array([body.id for body, _ in self.robots], dtype=np.uintp),
                np.array([control.id for _, control in self.robots], dtype=np.uintp))

    def refresh(self) -> None:
        """Read every body from the Space again (needed only after moving bodies directly)."""
        self._records.read()
        self._fresh = True

    def poses(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return (N, 2) float64 centres in metres and (N,) float64 yaws in [-pi, pi)."""
        position, yaw = self.pose_arrays()
        return position.copy(), yaw.copy()

    def pose_arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the poses as `poses` does, as read-only arrays shared with this object."""
        if not self._fresh:
            self.refresh()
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
        self.pose_arrays()  # the write needs the current velocities of every body
        self._records.write_control_velocities(linear_m_s[None], angular_rad_s[None])
        self.advance()

    def advance(self) -> None:
        """Run the physics sub-steps of one control step with the velocities as they are.

        The first sub-step goes through pymunk's `Space.step`, which checks newly added bodies
        and applies what its callbacks deferred; the others call Chipmunk's `cpSpaceStep`
        itself, which is all `Space.step` does beyond that. Nothing here adds, removes or
        calls back during a step, so the result is the same, bit for bit, and the wrapper's
        Python cost is paid once per control step instead of once per sub-step
        (`bench/bench_simulation.py` prints what it costs). `pymunk._chipmunk` is pymunk's
        own binding of Chipmunk, not a public API: pymunk is pinned (7.4.0), and the
        simulator's golden file (`tests/maple_sim/test_simulation_golden.py`) holds the bits
        this must keep.
        """
        dt = CONTROL_PERIOD_S / self.substeps
        self.space.step(dt)
        space = self.space._space
        for _ in range(self.substeps - 1):
            chipmunk.cpSpaceStep(space, dt)
        self._fresh = False


class BodyRecords:
    """The last `pymunk.batch` read of K episode spaces, with each robot's row in it.

    Rows come in Chipmunk's order with the static body among them, so they are mapped by
    body id; the mapping is recomputed only when the ids or their order change. The K
    spaces are read into one buffer, one after the other, and written from one array, so
    what follows costs a few numpy calls whatever K is, and a step's read and write cost
    one `pymunk.batch` call per space and nothing more per space.

    Args:
        spaces: the K Spaces.
        robot_ids: (K, N) body ids of each Space's e-pucks.
        control_ids: (K, N) body ids of their control bodies.
    """

    def __init__(self, spaces: tuple[pymunk.Space, ...], robot_ids: NDArray[np.uintp],
                 control_ids: NDArray[np.uintp]) -> None:
        read, write = (pymunk.batch.get_body_layout(_STATE_FIELDS),
                       pymunk.batch.get_body_layout(_VELOCITY_FIELDS))
        self._stride = read.float_stride
        self._angle_at, self._position_at = read[_Fields.ANGLE][0], read[_Fields.POSITION][0]
        self._linear_at = write[_Fields.VELOCITY][0]
        self._angular_at = write[_Fields.ANGULAR_VELOCITY][0]
        self._velocity_columns = np.zeros(write.float_stride, dtype=np.intp)  # read column
        self._velocity_columns[self._linear_at:self._linear_at + 2] = (  # of each written one
            np.arange(2) + read[_Fields.VELOCITY][0])
        self._velocity_columns[self._angular_at] = read[_Fields.ANGULAR_VELOCITY][0]
        self._spaces, self._robot_ids, self._control_ids = spaces, robot_ids, control_ids
        self._read = pymunk.batch.Buffer()
        self._writes: tuple[pymunk.batch.Buffer, ...] = ()
        self._ids = b''
        self._robot_rows = self._control_rows = np.zeros((len(spaces), 0), dtype=np.intp)
        self._floats = np.zeros((0, self._stride))
        self._velocities = np.zeros((0, write.float_stride))  # the write buffers' storage
        self.position_m = self.yaw_rad = np.zeros((len(spaces), 0))

    def read(self) -> None:
        """Read every body's id, angle, position and velocities; set position_m and yaw_rad.

        position_m is (K, N, 2) float64 metres and yaw_rad (K, N) float64 in [-pi, pi), both
        read-only and replaced (never changed) by the next read.
        """
        self._read.clear()
        for space in self._spaces:  # each read appends to the buffer
            pymunk.batch.get_space_bodies(space, _STATE_FIELDS, self._read)
        ids = bytes(self._read.int_buf())
        if ids != self._ids:
            self._map_rows(ids)
        self._floats = np.frombuffer(bytes(self._read.float_buf()), dtype=np.float64
                                     ).reshape(-1, self._stride)
        position = self._floats[self._robot_rows, self._position_at:self._position_at + 2]
        yaw = np.remainder(self._floats[self._robot_rows, self._angle_at] + np.pi,
                           2.0 * np.pi) - np.pi
        position.setflags(write=False)
        yaw.setflags(write=False)
        self.position_m, self.yaw_rad = position, yaw

    def _map_rows(self, ids: bytes) -> None:
        """Find each robot's and each control body's row in the joined read `ids`.

        Each space is read again alone, to learn which rows are its own; the write buffers
        are set to point into one array shaped as the joined read.
        """
        robot_rows, control_rows, starts, each = [], [], [0], []
        for k, space in enumerate(self._spaces):
            alone = pymunk.batch.Buffer()
            pymunk.batch.get_space_bodies(space, _Fields.BODY_ID, alone)
            each.append(bytes(alone.int_buf()))
            found = np.frombuffer(each[-1], dtype=np.uintp)
            robot_rows.append(starts[-1] + _rows_of(found, self._robot_ids[k]))
            control_rows.append(starts[-1] + _rows_of(found, self._control_ids[k]))
            starts.append(starts[-1] + found.size)
        if b''.join(each) != ids:
            raise RuntimeError('the bodies of the pymunk Spaces changed while being read')
        self._robot_rows, self._control_rows = np.stack(robot_rows), np.stack(control_rows)
        self._velocities = np.zeros((starts[-1], self._velocities.shape[1]))
        self._writes = tuple(pymunk.batch.Buffer() for _ in self._spaces)
        for k, buffer in enumerate(self._writes):
            buffer.set_float_buf(self._velocities[starts[k]:starts[k + 1]])
        self._ids = ids

    def write_control_velocities(self, linear: NDArray[np.float64],
                                 angular: NDArray[np.float64]) -> None:
        """Set the (K, N, 2) velocities and (K, N) angular velocities of the control bodies.

        Every other body keeps the velocities of the last read, which must be current.
        """
        velocities = self._velocities  # every body, write layout; the buffers point into it
        np.take(self._floats, self._velocity_columns, axis=1, out=velocities)
        velocities[self._control_rows, self._linear_at:self._linear_at + 2] = linear
        velocities[self._control_rows, self._angular_at] = angular
        for space, buffer in zip(self._spaces, self._writes, strict=True):
            pymunk.batch.set_space_bodies(space, _VELOCITY_FIELDS, buffer)


def _rows_of(ids: NDArray[np.uintp], wanted: NDArray[np.uintp]) -> NDArray[np.intp]:
    """Return the row of each wanted body id in a batch record (ids come in any order)."""
    order = np.argsort(ids)
    found = order[np.searchsorted(ids, wanted, sorter=order)]
    if not np.array_equal(ids[found], wanted):
        raise RuntimeError('a body of the episode is missing from its pymunk Space')
    return found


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
