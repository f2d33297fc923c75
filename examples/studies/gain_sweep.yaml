# Gain sweep (README, Studies): joint 2's proportional and derivative gains on a 6 × 6 grid,
# the paper's 10 s maneuver, 5 control periods of measurement delay (a realtime run's late
# commands): the heat map shows the max tracking error over both joints.
#   sweep examples/studies/gain_sweep.yaml
name: gain_sweep
parameters:
  pid.kp[1]: {grid: [0.1, 0.2, 0.4, 0.6, 0.9, 1.2]}
  pid.kd[1]: {grid: [0.003, 0.006, 0.013, 0.025, 0.04, 0.06]}
options: {command_delay: 5}
heatmap: {x: 'pid.kp[1]', y: 'pid.kd[1]', metric: max_error_rad}
