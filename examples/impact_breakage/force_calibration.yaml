# Force-velocity correlation of the breakage model (eq. 10.3, maxCF = a v), written by
# `sintertwin calibrate-force`: per template the median peak compressive force of 1000
# random-orientation impacts at each speed, a by least squares through the origin; the power law
# a = coefficient (m / reference_mass)^exponent over the templates' masses (Figure 10.12) covers the rest.
# Reference it from a scenario: breakage: {calibration: THIS_FILE}.
scenario: "examples/impact_breakage/impact_breakage.yaml"
coefficient: 3357.33 N s/m
exponent: 0.603908
reference_mass: 1 kg
# log-log R^2 of the power law: 0.9998
templates:
  # median peak forces [N] at [6, 12, 18, 24] m/s: [2700.4, 5752.5, 9399.6, 13226]
  - {name: "40_sinterC", mass: 47 g, a: 529.494 N s/m, impacts: 1000, velocities: [6, 12, 18, 24], r2: 0.98594}
  # median peak forces [N] at [6, 12, 18, 24] m/s: [1837.5, 3980.8, 6395.9, 8925.7]
  - {name: "25_ptc_2_v0", mass: 24.5665 g, a: 359.388 N s/m, impacts: 1000, velocities: [6, 12, 18, 24], r2: 0.98905}
  # median peak forces [N] at [6, 12, 18, 24] m/s: [1731.8, 3774.7, 6021.2, 8364.1]
  - {name: "25_ptc_2_v1", mass: 22.4335 g, a: 337.783 N s/m, impacts: 1000, velocities: [6, 12, 18, 24], r2: 0.99045}
