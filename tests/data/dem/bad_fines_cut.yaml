# expect: 17:14 an inner edge of 'classes'
name: bad
duration: 1 ms
time_step: 5e-6 s
materials:
  - {name: sinter_C, density: 1455 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.3}
interactions:
  - {pair: [sinter_C, sinter_C], restitution: 0.75, static_friction: 0.62, rolling_friction: 0.5}
  - {pair: [sinter_C, steel], restitution: 0.43, static_friction: 0.54, rolling_friction: 0.2}
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm}}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
breakage:
  material: ../../../configs/materials/sinter_C.yaml
  fines_cut: 7 mm
  breakable:
    - {template: 40_sinterC}
