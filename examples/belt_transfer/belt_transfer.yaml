# A transfer point in miniature: sinter fed at 20 t/h onto a troughed belt running at 1.5 m/s, thrown off
# its head end against a baffle plate, sliding down a 45-degree chute; particles leaving the domain are
# deleted and counted as outflow. Spheres for speed (the fines and non-breakable classes of section 12.3
# are spheres too). Run:  ./build/sintertwin dem examples/belt_transfer/belt_transfer.yaml
name: belt_transfer
duration: 0.6 s
time_step: 2e-5 s
max_speed: 6 m/s
seed: 7
materials:
  - {name: sinter, density: 3717 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: rubber, density: 1200 kg/m3, shear_modulus: 5 MPa, poisson: 0.45}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.25}
interactions:
  - {pair: [sinter, sinter], restitution: 0.75, static_friction: 0.62, rolling_friction: 0.5}
  - {pair: [sinter, rubber], restitution: 0.5, static_friction: 0.8, rolling_friction: 0.5}
  - {pair: [sinter, steel], restitution: 0.43, static_friction: 0.839, rolling_friction: 0.5}
templates:
  - {name: 40_sinter, material: sinter, shape: {type: sphere, diameter: 40 mm}, density: 2000 kg/m3}
  - {name: 25_sinter, material: sinter, shape: {type: sphere, diameter: 25 mm}, density: 2000 kg/m3}
walls:
  - name: belt
    type: trough_belt
    material: rubber
    start: [-0.6, 0, 0]
    length: 0.6 m
    width: 400 mm
    trough_angle: 20 deg
    motion: {type: conveyor, velocity: [1.5, 0, 0]}
  - name: baffle
    type: chute_baffle
    material: steel
    baffle_bottom: [0.35, 0, -0.25]
    width: 500 mm
    baffle_height: 400 mm
    chute_length: 400 mm
    chute_angle: 45 deg
factories:
  - type: mass_flow
    rate: 20 t/h
    psd: {40_sinter: 0.6, 25_sinter: 0.4}
    min: [-0.58, -0.08, 0.03]
    max: [-0.45, 0.08, 0.10]
    velocity: [1.0, 0, 0]
domain: {min: [-1, -1, -0.8], max: [1, 1, 1]}
sensors:
  - {type: psd_box, name: on_chute, min: [-0.2, -0.3, -0.6], max: [0.4, 0.3, 0.2], sizes: [6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm]}
output: {interval: 0.05 s, vtk: true}
