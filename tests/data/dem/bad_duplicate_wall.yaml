# expect: 13:12 a new wall name
name: bad
duration: 1 ms
time_step: 5e-6 s
materials:
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.3}
interactions:
  - {pair: [steel, steel], restitution: 0.5, static_friction: 0.5}
templates:
  - {name: 10_ball, material: steel, shape: {type: sphere, diameter: 10 mm}}
walls:
  - {name: floor, type: plane, material: steel}
  - {name: floor, type: plate, material: steel, size: [1, 1]}
