# expect_velocity: 0 7.97 0 2.5 0.02
# expect_spin: 0 0 690 0 2
# expect_ledger: 0.01
# Damped gross sliding (Chung and Ooi's test 4 at 60 degrees, e 0.5): alumina at 10 m/s, mu 0.092 on a rigid
# plane. The contact slides throughout, so the impulses are J_n = m (1 + e) v_n and J_t = mu J_n:
# v_x = 8.660 - 0.092 x 1.5 x 5 = 7.970 m/s, v_z = 0.5 x 5 = 2.5 m/s, omega_y = 2.5 J_t / (m R) = 690 rad/s.
name: hertz_damped_sliding
duration: 1.5e-5 s
time_step: 3e-8 s
max_speed: 5 m/s
gravity: [0, 0, 0]
contact_model: {elastic: hertz_mindlin, rolling: none}
materials:
  - {name: alumina, density: 4000 kg/m3, shear_modulus: 154471.5 MPa, poisson: 0.23}
  - {name: plate, density: 7800 kg/m3, rigid: true}
interactions:
  - {pair: [alumina, alumina], restitution: 0.5, static_friction: 0.092}
  - {pair: [alumina, plate], restitution: 0.5, static_friction: 0.092}
templates:
  - {name: 5_alumina, material: alumina, shape: {type: sphere, diameter: 5 mm}}
walls:
  - {name: plate, type: plane, material: plate}
factories:
  - type: bodies
    list:
      - {template: 5_alumina, position: [0, 0, 0.00250075], velocity: [8.660254, 0, -5]}
output: {interval: 0, vtk: false}
