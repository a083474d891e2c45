"""The pid_controller node in its own process: gains from a params file, changed live.

The test process publishes one tick (joint states, then cmd_vel) at a time and reads the wheel
command that answers it; it changes gains through the node's ``SetParameters`` service.
"""

from geometry_msgs.msg import Twist
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import JointState

from fuzzy_apf_nav.ros.node_tools import RELIABLE_QOS
from fuzzy_apf_nav.tuning.tune_pid import write_gains
from ros_helpers import RosTestNode
from tick_messages import joints, TICK, tick_of, twist

pytestmark = pytest.mark.ros

#: velocity kp 2, no integral or derivative: u = feedforward 5 V + kp e_v for v_ref 0.5 at rest.
GAINS = (2.0, 0.0, 0.0, 1.5, 0.0, 0.0)


class Ticks:
    """Publish ticks to the node and collect its answers."""

    def __init__(self, ros):
        """Create the publishers and the wheel_command subscription on ``ros``'s node."""
        self.ros = ros
        self.answers = []
        ros.node.create_subscription(JointState, '/wheel_command', self.answers.append,
                                     RELIABLE_QOS)
        self.joints = ros.node.create_publisher(JointState, '/joint_states', RELIABLE_QOS)
        self.cmd = ros.node.create_publisher(Twist, '/cmd_vel', RELIABLE_QOS)
        self.k = 0

    def answer(self, v=0.5, attempts=1):
        """Send tick(s) until one is answered; return the voltages of its answer."""
        for _ in range(attempts):
            self.k += 1
            k = self.k
            self.joints.publish(joints(k * TICK))
            self.cmd.publish(twist(v, 0.0))
            if self.ros.spin_until(lambda: any(tick_of(m) == k for m in self.answers), 1.0):
                reply = [m for m in self.answers if tick_of(m) == k]
                assert len(reply) == 1                       # one command per tick
                return tuple(reply[0].effort)
        raise AssertionError(f'no wheel command after {attempts} ticks')


def set_parameter(ros, client, name, value):
    """Set one double parameter through SetParameters; return the SetParametersResult."""
    request = SetParameters.Request()
    request.parameters = [Parameter(name=name, value=ParameterValue(
        type=ParameterType.PARAMETER_DOUBLE, double_value=value))]
    response = ros.call(client, request, timeout_sec=10.0)
    assert response is not None, 'no answer from set_parameters'
    return response.results[0]


def test_gains_from_params_file_then_changed_live(ros_processes, tmp_path):
    """Params-file gains apply; a valid change alters the next command, an invalid one not."""
    gains_file = tmp_path / 'pid_gains.yaml'
    write_gains(gains_file, GAINS, 'test gains')
    ros_processes('fuzzy_apf_nav.nodes.pid_controller', params={'use_sim_time': True},
                  ros_args=['--params-file', str(gains_file)])
    with RosTestNode(ros_processes.domain_id) as ros:
        ticks = Ticks(ros)
        client = ros.node.create_client(SetParameters, '/pid_controller/set_parameters')
        assert client.wait_for_service(timeout_sec=30.0)
        u_left, u_right = ticks.answer(attempts=30)
        assert (u_left, u_right) == (pytest.approx(6.0), pytest.approx(6.0))   # 5 + 2 * 0.5

        result = set_parameter(ros, client, 'velocity_kp', 4.0)
        assert result.successful, result.reason
        assert ticks.answer() == (pytest.approx(7.0), pytest.approx(7.0))      # 5 + 4 * 0.5

        result = set_parameter(ros, client, 'velocity_kp', -1.0)
        assert not result.successful
        assert 'velocity_kp' in result.reason and '-1.0' in result.reason
        result = set_parameter(ros, client, 'angle_kd', float('nan'))
        assert not result.successful and 'angle_kd' in result.reason
        assert ticks.answer() == (pytest.approx(7.0), pytest.approx(7.0))      # unchanged

        result = set_parameter(ros, client, 'velocity_ki', 20.0)               # integral on
        assert result.successful, result.reason
        # e 0.5 over one period: ki I = 20 * 0.5 * 0.05 = 0.5 V more.
        assert ticks.answer() == (pytest.approx(7.5), pytest.approx(7.5))
