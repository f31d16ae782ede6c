"""The bridge's core: driver values to RM1.1 readings in RM1.1's order, and when to stop."""

from __future__ import annotations

import pytest

from maple_controller import driver_bridge as bridge
from maple_controller import epuck2_driver as driver
from maple_controller.calibration import DEFAULT_CALIBRATION
from maple_controller.reference_model import GROUND_SENSOR_OFFSETS_M, LABEL_ANGLES_RAD
from support import epuck2_driver_model as model


def filled(ground_module=True, now=0.0, proximity=(100,) * 8, light=(3896,) * 8,
           ground=(300,) * 3):
    sample = bridge.DriverSample(ground_module)
    for i in range(8):
        sample.set_proximity(i, driver.intensity_to_range(proximity[i]), now)
        sample.set_light(i, float(light[i]), now)
    for i in range(3):
        sample.set_ground(i, driver.ground_raw_to_range(ground[i]), now)
    return sample


def test_rm11_reading_k_is_the_driver_sensor_at_the_same_angle():
    for k, sensor in enumerate(bridge.RING_ORDER):
        gap = (LABEL_ANGLES_RAD[k] - model.PROXIMITY_ANGLES_RAD[sensor]) % 6.283185307179586
        # within 6 degrees: 17/15, 50/45, 90/90, 150/150, ...
        assert min(gap, 6.283185307179586 - gap) < 0.1
    # the driver's gs0 is at y = +9 mm, gs2 at -9 mm; RM1.1's ground 0 at -9 mm
    assert [0.009 - 0.009 * bridge.GROUND_ORDER[k] for k in range(3)] == pytest.approx(
        [y for _, y in GROUND_SENSOR_OFFSETS_M])


def test_an_obstacle_at_ps0_is_rm11s_last_proximity_reading():
    sample = filled(proximity=(3000, 100, 100, 100, 100, 100, 100, 1550))
    values = sample.readings(DEFAULT_CALIBRATION)
    assert values.proximity == (0.5, 0, 0, 0, 0, 0, 0, 1.0)


def test_light_and_ground_are_normalised_and_reordered():
    values = filled(light=(0,) + (3896,) * 7, ground=(1000, 650, 300)).readings(
        DEFAULT_CALIBRATION)
    assert values.light == (0,) * 7 + (1.0,)
    assert values.ground == (0.0, 0.5, 1.0)


def test_without_a_ground_module_no_ground_is_awaited_or_given():
    sample = bridge.DriverSample(ground_module=False)
    for i in range(8):
        sample.set_proximity(i, driver.intensity_to_range(100), 1.0)
        sample.set_light(i, 3896.0, 1.0)
    assert sample.fresh(1.1) and sample.readings(DEFAULT_CALIBRATION).ground is None


def test_a_sample_is_fresh_only_once_complete_and_for_two_control_periods():
    sample = bridge.DriverSample()
    assert sample.oldest_arrival() is None and not sample.fresh(0.0)
    sample = filled(now=1.0)
    assert sample.fresh(1.2) and not sample.fresh(1.2001)
    sample.set_proximity(3, driver.intensity_to_range(500), 1.15)
    assert not sample.fresh(1.25)  # one sensor fresh does not make the others so



def test_one_group_of_raw_values_is_given_while_each_of_it_is_fresh():
    sample = bridge.DriverSample()
    for i in range(8):
        sample.set_light(i, 3000.0 + i, 1.0)
    assert sample.fresh_raw('ps', 1.0) is None  # never arrived
    assert sample.fresh_raw('ls', 1.2) == [3000.0 + i for i in range(8)]
    assert sample.fresh_raw('ls', 1.2001) is None
    assert bridge.DriverSample(ground_module=False).fresh_raw('gs', 0.0) is None

@pytest.mark.parametrize('now, fresh, command, tick, reason', [
    (10.0, True, 9.9, 9.95, None),
    (10.0, True, 9.9, None, 'no control step is running'),
    (10.0, True, 9.9, 9.7, 'no control step is running'),
    (10.0, False, 9.9, 9.95, "the driver's readings are stale"),
    (10.0, True, None, 9.95, 'no command from the controller'),
    (10.0, True, 9.79, 9.95, 'no command from the controller'),
])
def test_the_wheels_stop_when_anything_is_older_than_two_periods(now, fresh, command, tick,
                                                                 reason):
    assert bridge.stop_reason(now, fresh, command, tick) == reason
