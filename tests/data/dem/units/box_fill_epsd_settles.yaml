# Unit case: box_fill_settles with the elastic-plastic spring rolling law: 20 UV-sphere polyhedra dropped
# into a closed-bottom box settle, the container carries their whole weight, they come to rest, and a run
# restarted halfway ends bit for bit where the full run ends (the springs' torques are in the checkpoint).
# The pile's last rearrangement is at about 0.65 s (the wall's 10 ms means read 8.608 N from then on,
# with spikes of 10.6 N before): 1 s leaves the driver's window, the last quarter, after it. (At 0.8 s
# the window took in the last spike: within 1 % of the weight by chance, 1.011 after a change of the
# damping number in its 14th digit.)
# expect_wall_force_z: container weight 0.01
# expect_mean_velocity: 0.0 0.0 0.0 0.01
name: box_fill_epsd_settles
duration: 1.0 s
time_step: 2e-5 s
max_speed: 3 m/s
seed: 4
materials:
  - {name: sinter, density: 1455 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.25}
interactions:
  - {pair: [sinter, sinter], restitution: 0.3, static_friction: 0.62, rolling_friction: 0.5}
  - {pair: [sinter, steel], restitution: 0.3, static_friction: 0.54, rolling_friction: 0.5}
contact_model: {rolling: {model: epsd, viscous: 0.3}}
templates:
  - {name: 40_poly, material: sinter, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 10, n_theta: 8}}
walls:
  - {name: container, type: box, material: steel, min: [-0.1, -0.1, 0], max: [0.1, 0.1, 0.3], open_top: true}
factories:
  - {type: box_fill, template: 40_poly, count: 20, min: [-0.08, -0.08, 0.03], max: [0.08, 0.08, 0.25], random_orientation: true}
output: {interval: 0.1 s, vtk: false}
