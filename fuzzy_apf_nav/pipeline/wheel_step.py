"""One tick of the wheel control: ``cmd_vel`` and wheel speeds -> wheel voltages (section V).

The two PID loops of Fig. 6 (eq. 13, ``method/pid.py``) on the body velocity measured from the
wheel speeds. The pid_controller node and the in-process loop both call
:class:`WheelControlStep`.
"""

from fuzzy_apf_nav.basics.kinematics import wheels_to_body
from fuzzy_apf_nav.method.pid import (DEFAULT_ANGLE_GAINS, DEFAULT_VELOCITY_GAINS,
                                      WheelVelocityController)
from fuzzy_apf_nav.robot.geometry import RobotGeometry


class WheelControlStep:
    """The two PID loops of Fig. 6 of one tick: cmd_vel -> wheel voltages."""

    def __init__(self, control_period=0.05, velocity_gains=DEFAULT_VELOCITY_GAINS,
                 angle_gains=DEFAULT_ANGLE_GAINS, geometry=None, max_voltage=12.0,
                 motor_gain=2.0):
        """Set up both loops with gains (kp, ki, kd) for the control period."""
        self.geometry = geometry or RobotGeometry()
        self.controller = WheelVelocityController(
            velocity_gains, angle_gains, control_period, max_voltage=max_voltage,
            wheel_radius=self.geometry.wheel_radius,
            wheel_separation=self.geometry.wheel_separation, motor_gain=motor_gain)

    def __call__(self, cmd, wheel_speeds):
        """Return (u_left, u_right) in volts for ``cmd`` (v, omega) and wheel speeds (rad/s)."""
        v_meas, omega_meas = wheels_to_body(wheel_speeds[0], wheel_speeds[1],
                                            self.geometry.wheel_radius,
                                            self.geometry.wheel_separation)
        u_left, u_right = self.controller.update(cmd[0], cmd[1], v_meas, omega_meas)
        return float(u_left), float(u_right)
