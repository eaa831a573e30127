# expect: 14:5 particles that do not overlap at the start
# Polyhedra placed into a wall: 40 mm bodies with their centres 10 mm above the plate. The
# error names the factory's line, the pair and the depth, before anything is run or written.
name: bad_initial_wall_overlap
duration: 1 ms
time_step: 5e-6 s
max_speed: 10 m/s
parameters: ../../../configs/dem/thesis_ch10.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 12, n_theta: 10}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
factories:
  - {type: lattice, template: 40_sinterC, count: 4, origin: [0, 0, 0.01], spacing: 50 mm, per_row: 2, per_layer: 2}
output: {vtk: false}
