# Monte Carlo (README, Studies; bench/sweep_bench.py times it): the link masses and every
# joint stiffness ±20 % off the Table 1/2 values, 1000 Latin-hypercube samples of the
# paper's 10 s maneuver with the default gains.
#   sweep examples/studies/monte_carlo.yaml
name: monte_carlo
seed: 14
count: 1000
parameters:
  link.mass[0]: {latin-hypercube: {low: 0.8, high: 1.2}}
  link.mass[1]: {latin-hypercube: {low: 0.08, high: 0.12}}
  joint.k_xy[0]: {latin-hypercube: {low: 800.0, high: 1200.0}}
  joint.k_xy[1]: {latin-hypercube: {low: 800.0, high: 1200.0}}
  joint.k_z[0]: {latin-hypercube: {low: 4000.0, high: 6000.0}}
  joint.k_z[1]: {latin-hypercube: {low: 800.0, high: 1200.0}}
  joint.k_tilt[0]: {latin-hypercube: {low: 80.0, high: 120.0}}
  joint.k_tilt[1]: {latin-hypercube: {low: 0.8, high: 1.2}}
