# expect: 16:13 at most 100000 snapshots
# A run of 10^9 s with a snapshot every millisecond: refused before it starts writing files.
name: bad_snapshots
duration: 1e9 s
time_step: 5e-6 s
max_speed: 10 m/s
parameters: ../../../configs/dem/thesis_ch10.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 12, n_theta: 10}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
factories:
  - {type: lattice, template: 40_sinterC, count: 4, origin: [0, 0, 0.05], spacing: 50 mm, per_row: 2, per_layer: 2}
output:
  vtk: true
  interval: 1 ms
