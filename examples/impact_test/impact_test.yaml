# Figure 10.4 of the thesis: 25 identical 40 mm sinter C particles (18 x 18 UV-sphere polyhedra, 47 g,
# eq. 10.2 density 1455 kg/m3) hit a steel plate at 10 m/s; Hooke contacts with Tables 10.1 and 10.2.
# Run:  ./build/sintertwin dem examples/impact_test/impact_test.yaml --out results/impact_test
name: impact_test_10mps
duration: 6 ms
time_step: 5e-6 s
max_speed: 10 m/s
gravity: [0, 0, -9.81]
seed: 1
contact_model:
  elastic: hooke
  damping: {model: restitution, calibration: exact}
  tangential: coulomb_spring
  rolling: cdt
parameters: ../../configs/dem/thesis_ch10.yaml   # Tables 10.1 and 10.2
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 18, n_theta: 18}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
factories:
  # a 5 x 5 grid, 60 mm apart, 25 mm above the plate, moving down at 10 m/s, random orientations (section 10.4)
  - {type: lattice, template: 40_sinterC, count: 25, origin: [0, 0, 0.025], spacing: 60 mm, per_row: 5, per_layer: 5,
     velocity: [0, 0, -10], random_orientation: true}
sensors:
  - {type: psd_box, name: all, min: [-1, -1, -1], max: [1, 1, 1], sizes: [6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm, 50 mm]}
output: {interval: 1 ms, vtk: true}
