"""A picture of one episode: arena, floor, light, trajectories, final poses and the score.

`EpisodeRenderer` is a `StepObserver`: the batch runner hands it every step's poses and scores,
and on a completed batch it draws one of the batch's episodes to a PNG (the whole episode) or
a GIF (one frame every `frame_every` steps, written with matplotlib's PillowWriter). The arena
is drawn from `maple_sim.arena.markers.arena_markers`, the same markers the simulator node and
the recordings publish, so every picture shows the geometry the robots sensed. Drawing uses
matplotlib's Agg canvas directly (no pyplot, so no process-wide figure state).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
import textwrap

from matplotlib import colormaps
from matplotlib.animation import PillowWriter
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle
import numpy as np
from numpy.typing import NDArray

from maple_controller.contract.markers import ArenaMarker, MarkerShape
from maple_controller.reference_model import CONTROL_PERIOD_S, SensorReadings, WheelCommand
from maple_sim.arena.markers import arena_markers
from maple_sim.arena.mission import Mission
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.poses import RobotPoses

RENDER_SUFFIXES = ('.png', '.gif')
"""The file kinds `EpisodeRenderer` writes, chosen by the path's suffix."""
DEFAULT_FRAME_EVERY = 10
"""A GIF frame every 10 control steps (1 s of simulated time): 121 frames for 120 s."""
GIF_FRAMES_PER_S = 12
PNG_DPI = 110
GIF_DPI = 50
FIGURE_SIZE_IN = (9.0, 4.6)
ARENA_MARGIN_M = 0.08
TRAJECTORY_WIDTH = 0.8
TITLE_WIDTH_CHARS = 120
HEADING_WIDTH = 1.4
_ROBOT_COLOURS = 'tab20'
_LIGHT_COLOUR = '#ffcc00'


class RenderError(ValueError):
    """A render path that cannot be written (unknown suffix)."""


def check_render_path(path: Path) -> None:
    """Check that `path` names a kind of picture we write.

    Raises:
        RenderError: naming the path and the allowed suffixes.
    """
    if path.suffix.lower() not in RENDER_SUFFIXES:
        raise RenderError(f"render file '{path}': expected a name ending in "
                          f"{' or '.join(RENDER_SUFFIXES)}")


@dataclass(frozen=True)
class EpisodeTrace:
    """What was watched of one episode, steps 0..T.

    Attributes:
        position_m: (T + 1, N, 2) float64, every robot's centre at every step, metres.
        yaw_rad: (T + 1, N) float64, every robot's heading, radians.
        score: (T + 1,) float64, the objective so far after every step.
    """

    position_m: NDArray[np.float64]
    yaw_rad: NDArray[np.float64]
    score: NDArray[np.float64]

    @property
    def time_s(self) -> NDArray[np.float64]:
        """(T + 1,) float64, the simulated time of every step, seconds."""
        return np.arange(len(self.score)) * CONTROL_PERIOD_S


class EpisodeRenderer:
    """A `StepObserver` that draws one episode of a batch when the batch completes.

    Args:
        path: a `.png` (the whole episode) or `.gif` (an animation) file to write.
        mission: the episode's mission (its arena is drawn).
        episode: which episode of the batch (index along B).
        title: printed above the picture.
        frame_every: GIF only, steps between two frames.

    Raises:
        RenderError: on a path whose suffix is neither .png nor .gif.
    """

    def __init__(self, path: Path, mission: Mission, episode: int = 0, title: str = '',
                 frame_every: int = DEFAULT_FRAME_EVERY) -> None:
        check_render_path(path)
        if frame_every < 1:
            raise RenderError(f'frame_every must be at least 1, got {frame_every}')
        self.path, self.mission, self.episode = path, mission, episode
        self.title, self.frame_every = title, frame_every
        self._positions: list[NDArray[np.float64]] = []
        self._yaws: list[NDArray[np.float64]] = []
        self._scores: list[float] = []

    def on_sensing(self, step: int, readings: SensorReadings) -> None:
        """Readings are not drawn."""

    def on_commands(self, step: int, command: WheelCommand) -> None:
        """Commands are not drawn."""

    def on_tracking(self, step: int, poses: RobotPoses, scores: list[float]) -> None:
        """Keep the watched episode's poses and score at `step`."""
        self._positions.append(np.array(poses.position_m[self.episode]))
        self._yaws.append(np.array(poses.yaw_rad[self.episode]))
        self._scores.append(float(scores[self.episode]))

    def trace(self) -> EpisodeTrace:
        """Return what was watched so far."""
        return EpisodeTrace(np.array(self._positions), np.array(self._yaws),
                            np.array(self._scores))

    def close(self, completed: bool) -> None:
        """Write the picture, if the batch completed."""
        if completed:
            render_episode(self.path, self.mission, self.trace(), self.title, self.frame_every)


def render_episode(path: Path, mission: Mission, trace: EpisodeTrace, title: str = '',
                   frame_every: int = DEFAULT_FRAME_EVERY) -> Path:
    """Draw `trace` on `mission`'s arena to `path` (.png: final picture; .gif: animation).

    Raises:
        RenderError: on an unknown suffix or an empty trace.
        OSError: if the file cannot be written.
    """
    check_render_path(path)
    if len(trace.score) == 0:
        raise RenderError(f"render file '{path}': no step was watched")
    scene = _Scene(mission, trace, title)
    if path.suffix.lower() == '.png':
        scene.show_until(len(trace.score) - 1)
        scene.figure.savefig(path, dpi=PNG_DPI)
        return path
    writer = PillowWriter(fps=GIF_FRAMES_PER_S)
    with writer.saving(scene.figure, str(path), dpi=GIF_DPI):
        for step in gif_frame_steps(len(trace.score) - 1, frame_every):
            scene.show_until(step)
            writer.grab_frame()
    return path


def gif_frame_steps(last_step: int, frame_every: int) -> list[int]:
    """Return the steps drawn as GIF frames: 0, every `frame_every`-th, and the last."""
    steps = list(range(0, last_step + 1, frame_every))
    return steps if steps[-1] == last_step else [*steps, last_step]


class _Scene:
    """The figure's artists (arena once, robots and score updated per frame)."""

    def __init__(self, mission: Mission, trace: EpisodeTrace, title: str) -> None:
        self.trace = trace
        self.figure = Figure(figsize=FIGURE_SIZE_IN, layout='constrained')
        FigureCanvasAgg(self.figure)
        arena_axes, score_axes = self.figure.subplots(
            1, 2, gridspec_kw={'width_ratios': (1.0, 1.0)})
        draw_arena(arena_axes, mission)
        colours = colormaps[_ROBOT_COLOURS](np.arange(trace.position_m.shape[1]) % 20)
        self.paths = [arena_axes.plot([], [], color=c, lw=TRAJECTORY_WIDTH)[0] for c in colours]
        self.bodies = [arena_axes.add_patch(Circle((0.0, 0.0), EPUCK_RADIUS_M, fc=c, ec='k',
                                                   lw=0.5, zorder=5)) for c in colours]
        self.headings = arena_axes.add_collection(LineCollection(
            [], colors='k', linewidths=HEADING_WIDTH, zorder=6))
        self.score_line = _score_axes(score_axes, trace)
        self.clock = arena_axes.set_title('')
        if title:
            self.figure.suptitle(textwrap.fill(title, TITLE_WIDTH_CHARS), fontsize=8)

    def show_until(self, step: int) -> None:
        """Show the trajectories up to `step`, the robots at `step` and the score so far."""
        position, yaw = self.trace.position_m[step], self.trace.yaw_rad[step]
        for robot, (path, body) in enumerate(zip(self.paths, self.bodies, strict=True)):
            path.set_data(self.trace.position_m[:step + 1, robot, 0],
                          self.trace.position_m[:step + 1, robot, 1])
            body.center = tuple(position[robot])
        tips = position + EPUCK_RADIUS_M * np.stack([np.cos(yaw), np.sin(yaw)], axis=-1)
        self.headings.set_segments(np.stack([position, tips], axis=1))
        self.score_line.set_data(self.trace.time_s[:step + 1], self.trace.score[:step + 1])
        self.clock.set_text(f't = {self.trace.time_s[step]:.1f} s, '
                            f'score {self.trace.score[step]:g}')


def _score_axes(axes: Axes, trace: EpisodeTrace) -> Line2D:
    axes.set_xlim(0.0, max(float(trace.time_s[-1]), CONTROL_PERIOD_S))
    top = float(np.max(trace.score))
    axes.set_ylim(0.0, top * 1.1 if top > 0 else 1.0)
    axes.set_xlabel('time (s)')
    axes.set_ylabel('score')
    axes.grid(alpha=0.3)
    return axes.plot([], [], color='tab:blue', lw=1.5)[0]


def draw_arena(axes: Axes, mission: Mission) -> None:
    """Draw `mission`'s walls, floor regions and lights on `axes` (arena frame, metres)."""
    for marker in arena_markers(mission):
        _draw_marker(axes, marker)
    reach = mission.arena.boundary.circumradius_m + ARENA_MARGIN_M
    lights = [light.position_m[:2] for light in mission.lights]
    low = min([-reach] + [min(xy) - ARENA_MARGIN_M for xy in lights])
    high = max([reach] + [max(xy) + ARENA_MARGIN_M for xy in lights])
    axes.set_xlim(low, high)
    axes.set_ylim(low, high)
    axes.set_aspect('equal')
    axes.set_xlabel('x (m)')
    axes.set_ylabel('y (m)')


def _draw_marker(axes: Axes, marker: ArenaMarker) -> None:
    colour, z_order = marker.rgba, 1 + marker.position_m[2]
    if marker.shape is MarkerShape.TRIANGLE_LIST:
        triangles = np.reshape(np.array(marker.points_m)[:, :2], (-1, 3, 2))
        axes.add_collection(PolyCollection(triangles, facecolors=colour, edgecolors=colour,
                                           linewidths=0.5, antialiaseds=False, zorder=z_order))
    elif marker.shape is MarkerShape.CYLINDER:
        axes.add_patch(Circle(marker.position_m[:2], marker.scale_m[0] / 2.0, fc=colour,
                              ec='none', zorder=z_order))
    elif marker.shape is MarkerShape.CUBE:
        axes.add_patch(_wall(marker))
    elif marker.shape is MarkerShape.SPHERE:
        axes.plot(*marker.position_m[:2], marker='*', markersize=14, color=_LIGHT_COLOUR,
                  markeredgecolor='k', zorder=7)
        axes.annotate('light', marker.position_m[:2], textcoords='offset points',
                      xytext=(8, -3), fontsize=7)


def _wall(marker: ArenaMarker) -> Rectangle:
    """A wall box as a rectangle rotated by its yaw about its centre."""
    width, height = marker.scale_m[0], marker.scale_m[1]
    corner = (marker.position_m[0] - width / 2.0, marker.position_m[1] - height / 2.0)
    return Rectangle(corner, width, height, angle=math.degrees(marker.yaw_rad),
                     rotation_point='center', fc=marker.rgba, ec='k', lw=0.3, zorder=4)
