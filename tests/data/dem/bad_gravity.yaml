# expect: 5:10 at most 1e4 m/s2
name: bad
duration: 1 ms
time_step: 5e-6 s
gravity: [0, 1e308, -9.81]
materials:
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.3}
interactions:
  - {pair: [steel, steel], restitution: 0.5, static_friction: 0.5}
templates:
  - {name: 10_ball, material: steel, shape: {type: sphere, diameter: 10 mm}}
