# PID gains tuned by PSO (eq. 14, docs/pid_tuning.md): fuzzy-apf-nav tune-pid --seed 1 --swarm 100 --iterations 200
# fitness: tuned 0.0116226, defaults 0.0159323, Table 2 0.952154
# Load after config/pid_controller.yaml: --params-file <this file>
pid_controller:
  ros__parameters:
    velocity_kp: 24.0309
    velocity_ki: 2.49511
    velocity_kd: 0.0
    angle_kp: 3.52967
    angle_ki: 0.0
    angle_kd: 0.0
