# expect_velocity: 0 0 0 0.2 2e-4
# expect_ledger: 0.01
# Chung and Ooi's test 2: an alumina sphere (R 2.5 mm) meets a rigid plane at 0.2 m/s, elastic and
# frictionless (Hertz): it leaves at 0.2 m/s. The ledger stays at zero; the restart falls within the contact.
name: hertz_normal_alumina_plane
duration: 2e-5 s
time_step: 5e-8 s
max_speed: 0.2 m/s
gravity: [0, 0, 0]
contact_model: {elastic: hertz_mindlin, rolling: none}
materials:
  - {name: alumina, density: 4000 kg/m3, shear_modulus: 154471.5 MPa, poisson: 0.23}
  - {name: plate, density: 7800 kg/m3, rigid: true}
interactions:
  - {pair: [alumina, alumina], restitution: 1.0, static_friction: 0.0}
  - {pair: [alumina, plate], restitution: 1.0, static_friction: 0.0}
templates:
  - {name: 5_alumina, material: alumina, shape: {type: sphere, diameter: 5 mm}}
walls:
  - {name: plate, type: plane, material: plate}
factories:
  - type: bodies
    list:
      - {template: 5_alumina, position: [0, 0, 0.0025001], velocity: [0, 0, -0.2]}
output: {interval: 0, vtk: false}
