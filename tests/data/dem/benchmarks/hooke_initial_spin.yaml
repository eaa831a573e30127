# expect_velocity: 0 -0.7104 0 3.822 0.003
# expect_spin: 0 0 -2289.6 0 10
# expect_ledger: 0.01
# Chung and Ooi's test 6 (Hooke): an alumina sphere spinning at -3000 rad/s about y meets a rigid plane at
# 3.9 m/s head on, e 0.98, mu 0.092. Its contact point slides along +x throughout (omega R = 7.5 m/s against
# 3.5 mu (1 + e) v_n = 2.49 m/s): friction sends it off at v_x = -mu (1 + e) v_n = -0.7104 m/s, v_z = 3.822 m/s,
# and its spin falls by 2.5 x 0.7104 / R = 710.4 rad/s.
name: hooke_initial_spin
duration: 1.2e-6 s
time_step: 1.5e-9 s
max_speed: 3.9 m/s
gravity: [0, 0, 0]
contact_model: {elastic: hooke, rolling: none}
materials:
  - {name: alumina, density: 4000 kg/m3, shear_modulus: 154471.5 MPa, poisson: 0.23}
  - {name: plate, density: 7800 kg/m3, rigid: true}
interactions:
  - {pair: [alumina, alumina], restitution: 0.98, static_friction: 0.092}
  - {pair: [alumina, plate], restitution: 0.98, static_friction: 0.092}
templates:
  - {name: 5_alumina, material: alumina, shape: {type: sphere, diameter: 5 mm}}
walls:
  - {name: plate, type: plane, material: plate}
factories:
  - type: bodies
    list:
      - {template: 5_alumina, position: [0, 0, 0.00250003], velocity: [0, 0, -3.9], angular_velocity: [0, -3000, 0]}
output: {interval: 0, vtk: false}
