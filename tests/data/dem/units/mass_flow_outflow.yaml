# Unit case: a mass_flow factory feeds 10 t/h of spheres (two sizes) that fall out of the domain; what
# was fed is what is present plus what left, exactly, and the feed keeps its rate.
# expect_mass_balance: 1e-12
# expect_fed_rate: 10 t/h 0.05
name: mass_flow_outflow
duration: 0.2 s
time_step: 1e-5 s
max_speed: 5 m/s
seed: 5
materials:
  - {name: sinter, density: 2000 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
interactions:
  - {pair: [sinter, sinter], restitution: 0.5, static_friction: 0.6, rolling_friction: 0.1}
templates:
  - {name: 25_ball, material: sinter, shape: {type: sphere, diameter: 25 mm}}
  - {name: 16_ball, material: sinter, shape: {type: sphere, diameter: 16 mm}}
factories:
  - {type: mass_flow, rate: 10 t/h, psd: {25_ball: 0.7, 16_ball: 0.3}, min: [-0.1, -0.1, 0.0], max: [0.1, 0.1, 0.05],
     velocity: [0, 0, -2]}
domain: {min: [-0.5, -0.5, -0.15], max: [0.5, 0.5, 0.2]}
output: {interval: 0.05 s, vtk: false}
