"""Closed loop through the ROS graph: fuzzy_apf reaches paper_dynamic and trap_u, no collision.

Each world runs once with ``fuzzy-apf-nav run --controller fuzzy_apf`` (every node its own
process); the run must reach the goal with zero collisions, and its ``/odom`` must equal the
in-process loop's trajectory bit for bit (moving obstacles, the sensed map and the escape
behaviour included).
"""

import pytest

from test_lockstep import assert_in_process_equals, graph_run

pytestmark = [pytest.mark.ros, pytest.mark.e2e]


@pytest.mark.parametrize('name', ['paper_dynamic', 'trap_u'])
def test_fuzzy_apf_reaches_through_the_graph(name, tmp_path):
    """Reached, no collision, and the in-process trajectory."""
    summary, rows = graph_run(name, tmp_path)
    assert summary['outcome'] == 'reached', summary
    assert summary['collisions'] == 0 and summary['min_clearance_m'] > 0.0, summary
    assert_in_process_equals(name, rows)
