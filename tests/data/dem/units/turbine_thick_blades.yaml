# Unit case: polyhedra fall onto a cross-flow rotor whose blades are convex solids 12 mm thick (the
# transfer-point scene's turbine: exact contacts at the tips, section 12.4's rotor at 30 rpm here 120 rpm);
# the rotor delivers energy to the particles and the run restarts bit for bit.
# expect_wall_power_positive: rotor
name: turbine_thick_blades
duration: 0.08 s
time_step: 5e-6 s
max_speed: 10 m/s
seed: 7
materials:
  - {name: sinter, density: 2000 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.25}
interactions:
  - {pair: [sinter, sinter], restitution: 0.5, static_friction: 0.6, rolling_friction: 0.1}
  - {pair: [sinter, steel], restitution: 0.43, static_friction: 0.54, rolling_friction: 0.1}
templates:
  - {name: 25_body, material: sinter, shape: {type: uv_sphere, diameter: 30 mm, n_phi: 8, n_theta: 8}}
walls:
  - {name: rotor, type: blades, material: steel, count: 8, inner_diameter: 150 mm, outer_diameter: 400 mm, width: 200 mm,
     segments: 2, thickness: 12 mm, motion: {type: rotation, axis: [0, 1, 0], speed: 120 rpm}}
factories:
  - {type: lattice, template: 25_body, count: 12, origin: [-0.12, -0.05, 0.25], spacing: 50 mm, per_row: 6, per_layer: 12,
     velocity: [0, 0, -4], random_orientation: true}
output: {interval: 0.002 s, vtk: false}
