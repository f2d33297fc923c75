# Tuning (README, Studies): kp, ki, kd of both joints over the paper's 10 s maneuver,
# minimising the sum of the joints' max tracking errors, each trial also run 5 control
# periods late and kept only if it tracks there no worse than the defaults do.
#   tune examples/studies/tune_gains.yaml --out tuned.yaml && ./launch.sh --params tuned.yaml
name: tune_gains
seed: 0
trials: 40
delay: 5
parameters:
  pid.kp[0]: {uniform: {low: 0.5, high: 3.0}}
  pid.kp[1]: {uniform: {low: 0.2, high: 1.2}}
  pid.ki[0]: {uniform: {low: 1.0, high: 8.0}}
  pid.ki[1]: {uniform: {low: 1.0, high: 8.0}}
  pid.kd[0]: {uniform: {low: 0.03, high: 0.12}}
  pid.kd[1]: {uniform: {low: 0.005, high: 0.02}}
