"""The TF math (fuzzy_apf_nav/ros/tf_frames.py) against the simulator's own sensor geometry."""

import math

import pytest

from fuzzy_apf_nav.basics.kinematics import quaternion_from_yaw, wrap_angle
from fuzzy_apf_nav.ros.tf_frames import (mount_transforms, planar_transform, pose_transform,
                                         sensor_frame, Transform)
from fuzzy_apf_nav.robot.sensors import default_sensors, RangeSensorParams
from sim_world.range_sensing import sensor_origin

POSES = [(0.0, 0.0, 0.0), (1.5, -2.0, 0.7), (-3.0, 4.0, -2.9), (10.0, 0.5, math.pi)]


@pytest.mark.parametrize('radius', [0.2, 0.35])
@pytest.mark.parametrize('pose', POSES)
def test_sensor_frames_sit_where_the_simulator_casts_rays(radius, pose):
    """odom -> base_link -> range_<name> puts each cone at sensor_origin, facing its axis."""
    sensors = default_sensors() + (RangeSensorParams('rear', 3.0),)
    mounts = mount_transforms(radius, {s.name: s.mount_angle for s in sensors})
    odom = planar_transform('odom', 'base_link', *pose)
    assert [(t.parent, t.child) for t in mounts] == [
        ('base_link', f'range_{s.name}') for s in sensors]
    for sensor, mount in zip(sensors, mounts):
        expected = sensor_origin(sensor, pose, radius)
        assert odom.apply(*mount.translation[:2]) == pytest.approx(tuple(expected), abs=1e-12)
        assert mount.translation[2] == 0.0
        assert wrap_angle(odom.yaw + mount.yaw - (pose[2] + sensor.mount_angle)) == \
            pytest.approx(0.0, abs=1e-12)
        at_robot = sensor_origin(sensor, (0.0, 0.0, 0.0), radius)
        assert mount.translation[:2] == pytest.approx(tuple(at_robot), abs=1e-15)


def test_pose_transform_keeps_the_pose_numbers():
    """An odometry pose becomes its transform unchanged; a far-off quaternion is normalized."""
    q = quaternion_from_yaw(1.2)
    t = pose_transform('odom', 'base_link', (1.0, 2.0, 0.0), q)
    assert t.translation == (1.0, 2.0, 0.0) and t.rotation == q
    assert t.yaw == pytest.approx(1.2)
    scaled = pose_transform('odom', 'base_link', (0, 0, 0), tuple(2.0 * c for c in q))
    assert scaled.rotation == pytest.approx(q)
    assert sensor_frame('front') == 'range_front'


@pytest.mark.parametrize('args, reason', [
    (('odom', 'base_link', (math.nan, 0.0, 0.0), (0, 0, 0, 1)), 'non-finite'),
    (('odom', 'base_link', (0.0, 0.0, 0.0), (0, 0, 0, math.inf)), 'non-finite'),
    (('odom', 'base_link', (0.0, 0.0, 0.0), (0, 0, 0, 0)), 'zero quaternion'),
    (('', 'base_link', (0.0, 0.0, 0.0), (0, 0, 0, 1)), 'parent'),
    (('odom', None, (0.0, 0.0, 0.0), (0, 0, 0, 1)), 'child'),
    (('odom', 'base_link', (0.0, 0.0), (0, 0, 0, 1)), '3 translation'),
])
def test_bad_input_is_refused_naming_it(args, reason):
    """No transform is made of a non-finite number, a zero quaternion or a missing frame."""
    with pytest.raises(ValueError, match=reason):
        Transform(*args)


def test_mounts_refuse_a_bad_radius():
    """A negative or non-finite radius is refused."""
    for radius in (-0.1, math.nan):
        with pytest.raises(ValueError, match='radius'):
            mount_transforms(radius, {'front': 0.0})
