"""The walls as the sensor kernels read them: each inner face, its edge and outward normal."""

from __future__ import annotations

import numpy as np

from maple_sim.arena.mission import load_mission
from maple_sim.sensors.walls import WallGeometry

MISSION = load_mission('aggregation')


def test_faces_are_the_inner_edges_with_their_outward_normals():
    walls = WallGeometry.of(MISSION.arena)
    segments = MISSION.arena.wall_segments_m()
    np.testing.assert_array_equal(walls.faces[:, 0:2], segments[:, 0])
    np.testing.assert_array_equal(walls.faces[:, 2:4], segments[:, 1] - segments[:, 0])
    normals = walls.faces[:, 4:6]
    np.testing.assert_allclose(np.hypot(normals[:, 0], normals[:, 1]), 1.0)
    np.testing.assert_allclose((normals * walls.faces[:, 2:4]).sum(axis=1), 0.0, atol=1e-15)


def test_a_centre_s_clearance_from_each_face_is_its_signed_distance():
    walls = WallGeometry.of(MISSION.arena)
    point = np.array([0.3, -0.7])
    clearance = walls.apothem_m - walls.faces[:, 4:6] @ point
    signed = MISSION.arena.inner_boundary.signed_distances_m(point[None])[0]
    np.testing.assert_allclose(clearance, signed, atol=1e-15)
