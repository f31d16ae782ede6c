"""The light sensor: exp(-2 d / I), angular weighting, and line of sight past robots and walls."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from maple_controller.reference_model import LABEL_ANGLES_RAD
from maple_sim.arena.mission import load_mission, parse_mission
from maple_sim.poses import RobotPoses
from maple_sim.sensors.light import (
    light_readings,
    LIGHT_SENSOR_HEIGHT_M,
    lights_of,
)
from maple_sim.sensors.suite import sense
from maple_sim.sensors.walls import WallGeometry

FORAGING = load_mission('foraging')  # light of intensity 5 at (0, -1.25, 0.75)


def poses(positions, yaws):
    return RobotPoses(position_m=np.array([positions], dtype=np.float64),
                      yaw_rad=np.array([yaws], dtype=np.float64))


def light_values(robots, mission):
    return light_readings(robots.position_m, np.cos(robots.yaw_rad), np.sin(robots.yaw_rad),
                          lights_of(mission), WallGeometry.of(mission.arena))


def with_lights(shipped_document, lights):
    document = copy.deepcopy(shipped_document('foraging'))
    document['lights'] = lights
    return parse_mission(document, 'test.yaml', 'test')


def expected_readings(robot_xy, yaw, light_xyz, intensity):
    dx, dy = light_xyz[0] - robot_xy[0], light_xyz[1] - robot_xy[1]
    d = math.sqrt(dx ** 2 + dy ** 2 + (light_xyz[2] - LIGHT_SENSOR_HEIGHT_M) ** 2) / intensity
    base = math.exp(-2.0 * d) if d <= 2.5 else 0.0
    bearing = math.atan2(dy, dx) - yaw
    out = []
    for label in LABEL_ANGLES_RAD:
        gap = abs((bearing - label + math.pi) % (2 * math.pi) - math.pi)
        out.append(base * (1 - 2 * gap / math.pi) if gap < math.pi / 2 else 0.0)
    return np.array(out)


def test_a_robot_facing_the_light_reads_it_on_its_four_front_sensors():
    robot = poses([[0.0, -0.5]], [-math.pi / 2])  # facing the light, which is due south
    values = light_values(robot, FORAGING)[0, 0]
    base = math.exp(-2.0 * math.hypot(0.75, 0.75 - LIGHT_SENSOR_HEIGHT_M) / 5.0)  # 0.651
    expected = expected_readings((0.0, -0.5), -math.pi / 2, (0.0, -1.25, 0.75), 5.0)
    np.testing.assert_allclose(values, expected, atol=1e-12)
    assert values[0] == pytest.approx(base * (1 - 2 * 17.0 / 180.0), abs=1e-4)  # 17 deg
    gap_7 = 2 * math.pi - LABEL_ANGLES_RAD[7]  # 16.95 deg
    assert values[7] == pytest.approx(base * (1 - 2 * gap_7 / math.pi), abs=1e-12)
    np.testing.assert_array_equal(values[2:6], 0.0)  # 90 .. 270 deg face away


@pytest.mark.parametrize(('off_label', 'weight'), [(0.0, 1.0), (math.pi / 4, 0.5),
                                                    (-math.pi / 4, 0.5), (math.pi, 0.0)])
def test_the_weights_fall_linearly_to_zero_at_90_degrees_from_a_label_angle(off_label, weight):
    # The light lies due south of the robot, so its bearing is -pi / 2 - yaw.
    yaw = (-math.pi / 2 - (LABEL_ANGLES_RAD[2] + off_label) + math.pi) % (2 * math.pi) - math.pi
    value = light_values(poses([[0.0, -0.5]], [yaw]), FORAGING)[0, 0, 2]
    base = math.exp(-2.0 * math.hypot(0.75, 0.75 - LIGHT_SENSOR_HEIGHT_M) / 5.0)
    assert value == pytest.approx(weight * base, abs=1e-12)


def test_a_robot_touching_the_robot_in_front_is_in_its_shadow():
    # The line of sight rises 0.96 m per metre; 3.5 cm ahead it is 6.6 cm high, below the
    # neighbour's top (7.6 cm): occluded.
    robots = poses([[0.0, -0.5], [0.0, -0.57]], [-math.pi / 2, 0.0])
    values = light_values(robots, FORAGING)
    np.testing.assert_array_equal(values[0, 0], 0.0)
    assert values[0, 1].max() > 0.3  # the front robot is lit


def test_a_robot_3_cm_behind_another_sees_the_light_over_it():
    robots = poses([[0.0, -0.5], [0.0, -0.60]], [-math.pi / 2, 0.0])
    values = light_values(robots, FORAGING)
    np.testing.assert_allclose(
        values[0, 0], expected_readings((0.0, -0.5), -math.pi / 2, (0.0, -1.25, 0.75), 5.0))


def test_a_robot_beside_the_line_of_sight_does_not_occlude():
    robots = poses([[0.0, -0.5], [0.08, -0.55]], [-math.pi / 2, 0.0])
    assert light_values(robots, FORAGING)[0, 0].max() > 0.5


def test_a_low_light_outside_the_arena_is_hidden_by_the_wall(shipped_document):
    low = with_lights(shipped_document, [{'position': [0.0, -1.3, 0.05], 'intensity': 5.0}])
    high = with_lights(shipped_document, [{'position': [0.0, -1.3, 1.0], 'intensity': 5.0}])
    robot = poses([[0.0, -1.0]], [-math.pi / 2])
    np.testing.assert_array_equal(light_values(robot, low), 0.0)
    assert light_values(robot, high)[0, 0, 0] > 0.3


def test_a_light_farther_than_2_5_times_its_intensity_contributes_nothing(shipped_document):
    dim = with_lights(shipped_document, [{'position': [0.0, 0.0, 0.5], 'intensity': 0.2}])
    near = poses([[0.0, 0.0]], [0.0])  # d = 0.468 / 0.2 = 2.34: lit
    far = poses([[0.2, 0.0]], [math.pi])  # d = 0.509 / 0.2 = 2.55: beyond the cut
    assert light_values(near, dim)[0, 0].max() > 0.0
    np.testing.assert_array_equal(light_values(far, dim), 0.0)


def test_two_lights_add_up(shipped_document):
    east = {'position': [0.6, 0.0, 0.4], 'intensity': 2.0}
    west = {'position': [-0.6, 0.0, 0.4], 'intensity': 2.0}
    robot = poses([[0.0, 0.1]], [0.4])
    both = light_values(robot, with_lights(shipped_document, [east, west]))
    single = (light_values(robot, with_lights(shipped_document, [east]))
              + light_values(robot, with_lights(shipped_document, [west])))
    np.testing.assert_allclose(both, single, atol=1e-15)


def test_no_light_reads_zero_and_noise_stays_within_0_05_and_in_0_1():
    aggregation = load_mission('aggregation')
    robots = poses([[0.0, -0.5], [0.3, 0.3]], [-math.pi / 2, 1.0])
    np.testing.assert_array_equal(light_values(robots, aggregation), 0.0)
    expected = light_values(robots, FORAGING)
    for step in range(50):
        noisy = sense(robots, FORAGING, step, [4]).light
        assert (np.abs(noisy - expected) <= 0.05).all()
        assert ((noisy >= 0.0) & (noisy <= 1.0)).all()
