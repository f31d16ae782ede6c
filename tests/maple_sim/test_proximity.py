"""The proximity sensor: rays from the ring, the polynomial response, walls and peers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maple_controller.reference_model import LABEL_ANGLES_RAD, SENSOR_RING_RADIUS_M
from maple_sim.arena.mission import load_mission
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.placement import initial_poses
from maple_sim.poses import RobotPoses
from maple_sim.sensors.proximity import hit_distances, proximity_response, ray_angles_rad
from maple_sim.sensors.suite import sense
from maple_sim.sensors.walls import WallGeometry
from oracles import sensors

MISSION = load_mission('aggregation')
ARENA = MISSION.arena
FACE_X = ARENA.inner_boundary.apothem_m  # the inner face of the wall facing +x


def poses(positions, yaws):
    return RobotPoses(position_m=np.array([positions], dtype=np.float64),
                      yaw_rad=np.array([yaws], dtype=np.float64))


def ray_hit_distances(robots):
    return hit_distances(robots.position_m, robots.yaw_rad, WallGeometry.of(ARENA))


def proximity_values(robots):
    return proximity_response(ray_hit_distances(robots))


def polynomial(d):
    return 298.701 * d ** 2 - 36.8961 * d + 1.08212


def test_the_rays_point_at_11_25_degrees_plus_multiples_of_45():
    np.testing.assert_allclose(np.degrees(ray_angles_rad()), 11.25 + 45.0 * np.arange(8))


def test_the_response_is_the_reference_polynomial_clamped_and_zero_beyond_5_cm():
    d = np.array([0.0, 0.01, 0.02, 0.04, 0.05, 0.0500001, np.inf])
    value = proximity_response(d)
    assert value[0] == 1.0  # 1.08212 at contact, clamped
    np.testing.assert_allclose(value[1:4], polynomial(d[1:4]), rtol=1e-12)
    assert value[4] == 0.0  # the polynomial is -0.016 at 5 cm, clamped
    assert value[5] == 0.0 and value[6] == 0.0
    assert (np.diff(proximity_response(np.linspace(0.0, 0.05, 101))) <= 0.0).all()


def test_a_wall_2_cm_ahead_of_ray_0_reads_the_polynomial_at_label_angle_17_degrees():
    # Ray 0 (11.25 deg) points straight at the +x wall: turn the robot by -11.25 deg.
    yaw = -math.radians(11.25)
    robot = poses([[FACE_X - SENSOR_RING_RADIUS_M - 0.02, 0.0]], [yaw])
    values = proximity_values(robot)[0, 0]
    assert values[0] == pytest.approx(polynomial(0.02), abs=1e-9)  # 0.4637
    # Rays 1 and 7 leave the ring at +-45 deg to the wall normal.
    slanted = (0.02 + SENSOR_RING_RADIUS_M * (1 - math.cos(math.pi / 4))) / math.cos(math.pi / 4)
    assert values[1] == pytest.approx(polynomial(slanted), abs=1e-9)
    assert values[7] == pytest.approx(polynomial(slanted), abs=1e-9)
    np.testing.assert_array_equal(values[2:7], 0.0)
    # Reading 0 is reported at 17 deg, not at the ray's 11.25 deg (the reference's mismatch).
    assert math.degrees(LABEL_ANGLES_RAD[0]) == pytest.approx(17.0, abs=1e-3)


def test_the_noisy_reading_stays_within_0_05_of_the_model_value():
    robot = poses([[FACE_X - SENSOR_RING_RADIUS_M - 0.02, 0.0]], [-math.radians(11.25)])
    expected = proximity_values(robot)
    for step in range(50):
        noisy = sense(robot, MISSION, step, [3]).proximity
        assert (np.abs(noisy - expected) <= 0.05).all()
        assert ((noisy >= 0.0) & (noisy <= 1.0)).all()


def test_a_peer_1_cm_beyond_the_ring_is_seen_by_the_ray_pointing_at_it():
    angle = ray_angles_rad()[2]
    centre = (SENSOR_RING_RADIUS_M + 0.01 + EPUCK_RADIUS_M) * np.array(
        [math.cos(angle), math.sin(angle)])
    robots = poses([[0.0, 0.0], centre], [0.0, 0.0])
    values = proximity_values(robots)
    assert values[0, 0, 2] == pytest.approx(polynomial(0.01), abs=1e-9)  # 0.7432
    assert values[0, 0, 6] == 0.0  # the opposite ray sees nothing


def test_a_robot_far_from_everything_reads_zero():
    values = proximity_values(poses([[0.0, 0.0], [0.5, 0.5]], [0.3, 2.0]))
    np.testing.assert_array_equal(values, 0.0)


def brute_force_hits(robots):
    """The oracle's rays against every wall and every peer, robot by robot."""
    world = sensors.World.of(MISSION)
    nearest = np.array([
        [[min(hit) for hit in sensors.proximity_hits(world, swarm, robot, every=True)]
         for robot in range(len(swarm.x))]
        for swarm in map(sensors.swarm_of, robots.position_m, robots.yaw_rad)])
    return np.where(nearest <= 0.05, nearest, np.inf)


def test_casting_only_nearby_walls_and_peers_equals_casting_everything():
    placed = initial_poses(MISSION, [1, 2, 3, 4])
    # Squeeze the swarm towards the +x wall so that walls and peers are within reach.
    squeezed = RobotPoses(position_m=0.45 * placed.position_m + [0.6, 0.0],
                          yaw_rad=placed.yaw_rad)
    hits = ray_hit_distances(squeezed)
    assert np.isfinite(hits).any()
    np.testing.assert_array_equal(hits, brute_force_hits(squeezed))


@pytest.mark.parametrize('seed', range(6))
def test_crowded_swarms_at_the_walls_read_what_casting_everything_gives(seed):
    # Crowded swarms pressed against a wall, at random headings: many rays graze walls and
    # peers at the edge of their reach, where a pre-selection too narrow would drop a hit.
    rng = np.random.default_rng(seed)
    centre = rng.uniform(1.05, 1.15) * np.array([np.cos(seed), np.sin(seed)])
    position = centre + rng.uniform(-0.12, 0.12, size=(8, 20, 2))
    robots = RobotPoses(position_m=position, yaw_rad=rng.uniform(-np.pi, np.pi, size=(8, 20)))
    hits = ray_hit_distances(robots)
    assert np.isfinite(hits).sum() > 100
    np.testing.assert_array_equal(hits, brute_force_hits(robots))



@pytest.mark.parametrize('seed', range(12))
def test_rays_grazing_overlapping_peers_and_corners_read_what_casting_everything_gives(seed):
    # Overlapping bodies, centres past a face and clusters in a corner: the rays whose
    # pre-selection of walls and peers is at its edges.
    rng = np.random.default_rng(100 + seed)
    corner = MISSION.arena.inner_boundary.circumradius_m * 0.97
    centre = corner * np.array([np.cos(np.pi / 12), np.sin(np.pi / 12)])
    position = centre + rng.uniform(-0.07, 0.07, size=(16, 20, 2))
    robots = RobotPoses(position_m=position, yaw_rad=rng.uniform(-np.pi, np.pi, size=(16, 20)))
    hits = ray_hit_distances(robots)
    assert np.isfinite(hits).sum() > 500
    np.testing.assert_array_equal(hits, brute_force_hits(robots))
