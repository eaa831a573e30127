# expect: 14:5 a scenario that fits in 80 % of this machine's
# 10^8 polyhedra of 110 vertices: refused before anything is placed, with the estimate in the message.
name: bad_count_memory
duration: 1 ms
time_step: 5e-6 s
max_speed: 10 m/s
parameters: ../../../configs/dem/thesis_ch10.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 12, n_theta: 10}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
factories:
  - {type: lattice, template: 40_sinterC, count: 4, origin: [0, 0, 0.05], spacing: 50 mm, per_row: 2, per_layer: 2}
  - {type: lattice, template: 40_sinterC, count: 100000000, origin: [0, 0, 0.2], spacing: 50 mm, per_row: 1000,
     per_layer: 1000}
output: {vtk: false}
