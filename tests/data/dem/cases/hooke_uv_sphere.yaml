# expect_restitution: 0.37 0.025
# A regression case of the data-driven driver (tests/test_dem.cpp, Regression.*): 25 particles hit a steel
# plate at 5 m/s without gravity; the rebound speed ratio must match the configured sinter-steel e, and a
# run cut in half and restarted must end exactly where the full run ends. For UV-sphere polyhedra
# the translational rebound of random orientations is 0.37, below e = 0.43:
# part of the impact turns into spin (100 orientations, seeds 1-3: 0.368, 0.377, 0.380 with the former
# p-norm depth; 25 orientations with the smooth maximum depth: 0.357).
name: hooke_uv_sphere
duration: 2 ms
time_step: 2e-6 s
max_speed: 5 m/s
gravity: [0, 0, 0]
contact_model: {elastic: hooke, damping: {model: restitution, calibration: exact}, rolling: none}
materials:
  - {name: sinter_C, density: 1455 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.25}
interactions:
  - {pair: [sinter_C, sinter_C], restitution: 0.75, static_friction: 0.62}
  - {pair: [sinter_C, steel], restitution: 0.43, static_friction: 0.0}
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 12, n_theta: 10}}
walls:
  - {name: plate, type: plane, material: steel}
factories:
  - {type: lattice, template: 40_sinterC, count: 25, origin: [0, 0, 0.0215], spacing: 60 mm, per_row: 5, per_layer: 25,
     velocity: [0, 0, -5], random_orientation: true}
output: {interval: 0.5 ms, vtk: false}
