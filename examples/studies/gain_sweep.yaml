# Gain sweep (README, Studies): joint 2's proportional and derivative gains on a 5 × 5 grid,
# the paper's 10 s maneuver, 5 control periods of measurement delay (a realtime run's late
# commands): the heat map shows the max tracking error over both joints.
#   sweep examples/studies/gain_sweep.yaml
name: gain_sweep
parameters:
  pid.kp[1]: {grid: {low: 0.2, high: 1.0, num: 5}}
  pid.kd[1]: {grid: [0.005, 0.01, 0.013, 0.02, 0.03]}
options: {command_delay: 5}
heatmap: {x: 'pid.kp[1]', y: 'pid.kd[1]', metric: max_error_rad}
