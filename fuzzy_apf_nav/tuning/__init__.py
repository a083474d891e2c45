"""PSO tuning of the PID gains against the motor model (section VI, Tables 1-2)."""
