# A valid scenario whose output cannot fit on any test machine's disk: 10^4 polyhedra written to ParaView
# 10^5 times (about 11 TB). `sintertwin dem` refuses it before the first step, with the estimate.
name: huge_output
duration: 100 s
time_step: 5e-6 s
max_speed: 10 m/s
parameters: ../../../configs/dem/thesis_ch10.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 12, n_theta: 10}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
factories:
  - {type: lattice, template: 40_sinterC, count: 10000, origin: [0, 0, 0.05], spacing: 50 mm, per_row: 100, per_layer: 100}
output: {vtk: true, interval: 1.0001 ms}
