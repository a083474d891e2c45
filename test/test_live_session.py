"""A session driven from a Foxglove client alone: the live view, for real, end to end.

``fuzzy-apf-nav session WORLD --live 127.0.0.1:0`` (a free port) with no ROS tool in the test:
a real WebSocket client (``foxglove_ws_client``, the ``websockets`` package, speaking the
Foxglove protocol) subscribes to ``/odom`` and ``/sim/status`` and decodes them from the
advertised ``ros2msg`` schemas, clicks a goal as the 3D panel's "Publish pose" does (a client
channel on ``/goal_pose``, CDR), watches the robot reach it, sends garbage (bytes that are no
CDR, JSON of another shape), then a second goal in JSON, which is reached too. Ctrl-C ends the
session with exit 0 and both goals in ``summary.json``.
"""

import json
import math
import signal

import pytest

from foxglove_ws_client import FoxgloveClient, pose_stamped_cdr
from test_session import running_session

pytestmark = [pytest.mark.ros, pytest.mark.e2e]


def goal_outcomes(status):
    """Return ``{goal number: outcome}`` of a decoded DiagnosticArray."""
    return {int(s.name.split()[1]): s.message for s in status.status
            if s.name.startswith('goal ')}


def wait_outcome(client, number, outcome, seconds):
    """Read /sim/status until goal ``number`` has ``outcome``; return the last outcomes seen."""
    seen = {}
    for _, status in client.messages('/sim/status', timeout=seconds):
        seen = goal_outcomes(status)
        if seen.get(number) == outcome:
            break
    return seen


def test_a_goal_clicked_in_foxglove_is_reached(tmp_path):
    """Subscribe, decode /odom, publish goals (CDR, JSON) and garbage; both goals reached."""
    with running_session(tmp_path, '--live', '127.0.0.1:0') as (proc, run_dir, out, _):
        text = out.read_text()
        url = text.split('live view on ')[1].split(';')[0]
        assert url.startswith('ws://127.0.0.1:') and not url.endswith(':0'), url
        with FoxgloveClient(url, timeout=20.0) as client:
            client.subscribe('/odom')
            _, odom = next(client.messages('/odom', timeout=20.0))
            assert odom.header.frame_id == 'odom' and odom.child_frame_id == 'base_link'
            assert math.hypot(odom.pose.pose.position.x, odom.pose.pose.position.y) < 0.01
            client.unsubscribe('/odom')
            client.subscribe('/sim/status')
            goal = client.advertise('/goal_pose', 'geometry_msgs/msg/PoseStamped', 'cdr')
            client.publish(goal, pose_stamped_cdr(2.0, 0.5, 'odom'))
            assert wait_outcome(client, 1, 'reached', 30.0).get(1) == 'reached'
            position = None
            for _, odom in client.messages('/odom', timeout=5.0):
                position = (odom.pose.pose.position.x, odom.pose.pose.position.y)
                break
            assert math.dist(position, (2.0, 0.5)) < 0.3, position

            client.publish(goal, b'\x00\x01 not a pose')                  # garbage
            json_goal = client.advertise('/goal_pose', 'geometry_msgs/msg/PoseStamped', 'json')
            client.publish(json_goal, {'header': {'frame_id': 'odom'}, 'speed': 3})
            client.publish(json_goal, {'header': {'frame_id': 'odom'},
                                       'pose': {'position': {'x': 0.5, 'y': -0.5, 'z': 0.0},
                                                'orientation': {'w': 1.0}}})
            assert wait_outcome(client, 2, 'reached', 30.0).get(2) == 'reached'
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, out.read_text()
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert [(g['x'], g['y'], g['outcome']) for g in summary['goals']] == [
        (2.0, 0.5, 'reached'), (0.5, -0.5, 'reached')]
    warnings = (run_dir / 'logs' / 'live_view.log').read_text()
    assert warnings.count('/goal_pose') >= 2 and 'WARN' in warnings
