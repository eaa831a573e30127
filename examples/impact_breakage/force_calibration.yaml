# Force-velocity correlation of the breakage model (eq. 10.3, maxCF = a v), written by
# `sintertwin calibrate-force`: per template the median peak compressive force of 1000
# random-orientation impacts at each speed, a by least squares through the origin; the power law
# a = coefficient (m / reference_mass)^exponent over the templates' masses (Figure 10.12) covers the rest.
# Reference it from a scenario: breakage: {calibration: THIS_FILE}.
scenario: "examples/impact_breakage/impact_breakage.yaml"
coefficient: 2633.98 N s/m
exponent: 0.617974
reference_mass: 1 kg
# log-log R^2 of the power law: 1.0000
templates:
  # median peak forces [N] at [6, 12, 18, 24] m/s: [2399, 4788.3, 7177.1, 9534.8]
  - {name: "40_sinterC", mass: 47 g, a: 398.035 N s/m, impacts: 1000, velocities: [6, 12, 18, 24], r2: 0.99997}
  # median peak forces [N] at [6, 12, 18, 24] m/s: [1610.9, 3210.5, 4802.5, 6406.2]
  - {name: "25_ptc_2_v0", mass: 24.5665 g, a: 267.024 N s/m, impacts: 1000, velocities: [6, 12, 18, 24], r2: 0.99999}
  # median peak forces [N] at [6, 12, 18, 24] m/s: [1516.7, 3029, 4537.8, 6030.6]
  - {name: "25_ptc_2_v1", mass: 22.4335 g, a: 251.725 N s/m, impacts: 1000, velocities: [6, 12, 18, 24], r2: 0.99998}
