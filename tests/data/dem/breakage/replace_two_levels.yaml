# Breakage regression case: replacement on two levels, sinter C 40 mm polyhedra at 20 m/s onto a plate; a
# ceiling 80 mm up sends the rebounding fragments into a second impact, where they are judged again.
# expect_breakages_at_least: 3
# expect_fragment_decisions_at_least: 1
name: breakage_replace_two_levels
duration: 14 ms
time_step: 5e-6 s
max_speed: 20 m/s
seed: 3
parameters: ../../../../configs/dem/thesis_ch10.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 12, n_theta: 10}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: ceiling, type: plane, material: steel, point: [0, 0, 0.08], normal: [0, 0, -1]}
factories:
  - {type: lattice, template: 40_sinterC, count: 9, origin: [0, 0, 0.0205], spacing: 60 mm, per_row: 3, per_layer: 9,
     velocity: [0, 0, -20], random_orientation: true}
output: {interval: 3.5 ms, vtk: false}
breakage:
  material: ../../../../configs/materials/sinter_C.yaml
  classes: [50 mm, 40 mm, 25 mm, 16 mm, 10 mm, 6.3 mm]
  breakable: [{template: 40_sinterC}]
  levels: 2
  max_seeds: 6
  delay: 50
  seed: 11
  force_velocity: {coefficient: 1673 N s/m, exponent: 0.495}
