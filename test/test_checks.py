"""The shared range checks: every parameter class refuses a bad value by its name."""

import math

import numpy as np
import pytest

from fuzzy_apf_nav.method.apf import APFParams
from fuzzy_apf_nav.basics.checks import (check_fields, require_count, require_non_negative,
                                         require_positive)
from fuzzy_apf_nav.pipeline.dwa import DWAParams
from fuzzy_apf_nav.additions.escape import EscapeParams
from fuzzy_apf_nav.pipeline.avoidance_step import HandOverSettings
from fuzzy_apf_nav.pipeline.planner_step import PlannerConfig
from fuzzy_apf_nav.additions.sensed_map import MapParams
from fuzzy_apf_nav.method.pid import WheelVelocityController


@pytest.mark.parametrize('value', [0.0, -1.0, math.nan, math.inf, '1', None])
def test_require_positive_refuses_with_the_label_and_the_value(value):
    with pytest.raises(ValueError, match=r'^gain must be finite and > 0, got '):
        require_positive('gain', value)


def test_require_non_negative_takes_zero_and_refuses_below():
    require_non_negative('margin', 0.0)
    require_non_negative('margin', 3)
    with pytest.raises(ValueError, match=r'^margin must be finite and >= 0, got -0.1$'):
        require_non_negative('margin', -0.1)


@pytest.mark.parametrize('value', [2.5, 3.0, True, '3', None, 1])
def test_require_count_refuses_what_is_not_an_integer_at_least_the_minimum(value):
    with pytest.raises(ValueError, match=r'^rays must be an integer >= 2, got '):
        require_count('rays', value, 2)


def test_require_count_takes_python_and_numpy_integers():
    require_count('rays', 2, 2)
    require_count('rays', np.int64(7), 2)


def test_check_fields_names_the_class_and_field():
    class Box:
        size = 2.0
        gap = -1.0
    check_fields(Box(), positive=('size',))
    with pytest.raises(ValueError, match=r'^Box\.gap must be finite and >= 0, got -1\.0$'):
        check_fields(Box(), positive=('size',), non_negative=('gap',))


@pytest.mark.parametrize('build, message', [
    (lambda: APFParams(d0=math.nan), 'APFParams.d0: expected a finite number, got nan'),
    (lambda: APFParams(eta=-1.0), 'APFParams.eta: expected >= 0, got -1.0'),
    (lambda: EscapeParams(lookahead=0.0), 'EscapeParams.lookahead: expected >= 0.1, got 0.0'),
    (lambda: EscapeParams(proximity_weight=-2.0),
     'EscapeParams.proximity_weight: expected >= 0, got -2.0'),
    (lambda: MapParams(ttl=math.inf), 'MapParams.ttl: expected a finite number, got inf'),
    (lambda: MapParams(clear_margin=-0.1), 'MapParams.clear_margin: expected >= 0'),
    (lambda: DWAParams(horizon=math.inf), 'DWAParams.horizon must be finite and > 0'),
    (lambda: PlannerConfig(tangential=-1.0), 'PlannerConfig.tangential: expected >= 0'),
    (lambda: PlannerConfig(sectors=2.5), 'PlannerConfig.sectors: expected an integer, got 2.5'),
    (lambda: MapParams(max_points=0), 'MapParams.max_points: expected >= 1, got 0'),
    (lambda: DWAParams(w_samples=True), 'DWAParams.w_samples must be an integer >= 2'),
    (lambda: HandOverSettings(turn_speed=0.0),
     'HandOverSettings.turn_speed: expected >= 0.001, got 0.0'),
    (lambda: WheelVelocityController((1, 0, 0), (1, 0, 0), dt=math.nan),
     'WheelVelocityController.dt must be finite and > 0'),
])
def test_each_parameter_class_refuses_a_bad_value_by_name(build, message):
    with pytest.raises(ValueError) as refused:
        build()
    assert str(refused.value).startswith(message)
