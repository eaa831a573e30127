# Unit case: spheres fall onto a cross-flow rotor (curved blades about the y axis, 300 rpm, chapter
# 12); the rotor's torque and power are recorded, it delivers energy to the particles, and a rotating
# mesh restarts exactly.
# expect_wall_power_positive: rotor
name: turbine_blades
duration: 0.08 s
time_step: 1e-5 s
max_speed: 10 m/s
seed: 6
materials:
  - {name: sinter, density: 2000 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.25}
interactions:
  - {pair: [sinter, sinter], restitution: 0.5, static_friction: 0.6, rolling_friction: 0.1}
  - {pair: [sinter, steel], restitution: 0.43, static_friction: 0.54, rolling_friction: 0.1}
templates:
  - {name: 25_ball, material: sinter, shape: {type: sphere, diameter: 25 mm}}
walls:
  - {name: rotor, type: blades, material: steel, inner_diameter: 150 mm, outer_diameter: 400 mm, width: 200 mm,
     motion: {type: rotation, axis: [0, 1, 0], speed: 300 rpm}}
factories:
  - {type: lattice, template: 25_ball, count: 12, origin: [-0.12, -0.05, 0.25], spacing: 50 mm, per_row: 6, per_layer: 12,
     velocity: [0, 0, -4]}
output: {interval: 0.002 s, vtk: false}
