# expect: 14:121 planar quadrilateral
name: bad
duration: 1 ms
time_step: 5e-6 s
materials:
  - {name: sinter_C, density: 1455 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa}
interactions:
  - {pair: [sinter_C, sinter_C], restitution: 0.75, static_friction: 0.62}
  - {pair: [sinter_C, steel], restitution: 0.43, static_friction: 0.839}
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm}}
walls:
  - {name: chute, type: quads, material: steel, thickness: 10 mm, quads: [[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 0, 0], [1, 0, 0], [1, 1, 0.3], [0, 1, 0]]]}
factories:
  - {type: lattice, template: 40_sinterC, count: 1, origin: [0.5, 0.5, 0.5], spacing: 50 mm, per_row: 1, per_layer: 1}
