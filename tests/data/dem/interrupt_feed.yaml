# Interruption case: a mass flow of 40 mm polyhedra (sinter C) is thrown onto a plate at about 12 m/s and breaks there
# (replacement by fragments), then leaves the domain. Every kind of restart state is exercised: particles
# and contacts, the breakage model's records and draw stream, the feed's stream and what it owes, the
# outflow. Checkpoints every 0.3 s of wall time; the tests kill or interrupt it and resume it.
name: interrupt_feed
duration: 0.4 s
time_step: 5e-6 s
max_speed: 20 m/s
seed: 7
parameters: ../../../configs/dem/thesis_ch10.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 8, n_theta: 6}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
factories:
  - {type: mass_flow, rate: 40 t/h, psd: {40_sinterC: 1}, min: [-0.08, -0.08, 0.3], max: [0.08, 0.08, 0.36],
     velocity: [1.5, 0, -12]}
domain: {min: [-0.3, -0.3, -0.05], max: [0.15, 0.3, 0.5]}
output: {interval: 0.02 s, vtk: true, checkpoint: 0.3 s}
breakage:
  material: ../../../configs/materials/sinter_C.yaml
  classes: [50 mm, 40 mm, 25 mm, 16 mm, 10 mm, 6.3 mm]
  breakable: [{template: 40_sinterC}]
  max_seeds: 6
  seed: 11
  force_velocity: {coefficient: 1673 N s/m, exponent: 0.495}
