# expect: 8:49 expected a value in [0, 10]
name: bad
duration: 1 ms
time_step: 5e-6 s
materials:
  - {name: sinter_C, density: 1455 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa}
contact_model: {rolling: {model: epsd, viscous: -1}}
interactions:
  - {pair: [sinter_C, sinter_C], restitution: 0.75, static_friction: 0.62}
  - {pair: [sinter_C, steel], restitution: 0.43, static_friction: 0.839}
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm}}
walls:
  - {name: plate, type: plane, material: steel}
factories:
  - {type: lattice, template: 40_sinterC, count: 4, origin: [0, 0, 0.03], spacing: 50 mm, per_row: 2, per_layer: 2}
