# Unit case: flat sinter boxes resting on a conveyor plate (a mesh wall whose surface moves at 2 m/s,
# section 10.5) are dragged to belt speed by friction; boxes do not roll, so they end at exactly 2 m/s.
# expect_mean_velocity: 2.0 0.0 0.0 0.01
# expect_wall_force_z: belt weight 0.02
name: conveyor_boxes
duration: 0.4 s
time_step: 1e-5 s
max_speed: 3 m/s
seed: 2
materials:
  - {name: sinter, density: 2000 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: rubber, density: 1200 kg/m3, shear_modulus: 5 MPa, poisson: 0.45}
interactions:
  - {pair: [sinter, sinter], restitution: 0.5, static_friction: 0.6, rolling_friction: 0.1}
  - {pair: [sinter, rubber], restitution: 0.5, static_friction: 0.8, rolling_friction: 0.1}
templates:
  - {name: 40_box, material: sinter, shape: {type: box, size: [40 mm, 40 mm, 20 mm]}}
walls:
  - {name: belt, type: plate, material: rubber, centre: [0, 0, 0], size: [3, 1], motion: {type: conveyor, velocity: [2, 0, 0]}}
factories:
  - {type: lattice, template: 40_box, count: 6, origin: [0, 0, 0.0105], spacing: 80 mm, per_row: 3, per_layer: 6,
     random_orientation: false}
output: {interval: 0.05 s, vtk: false}
