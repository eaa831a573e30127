# ParaView case: polyhedra that break into fragments on a plate (the particle count changes between
# snapshots) and leave a small domain sideways, so the last snapshot may hold few or no particles. The
# test `paraview_reads_dem_fragments` opens its run.pvd in ParaView's own reader, step by step.
name: paraview_fragments
duration: 6 ms
time_step: 5e-6 s
max_speed: 20 m/s
seed: 3
parameters: ../../../configs/dem/thesis_ch10.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 12, n_theta: 10}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
factories:
  - {type: lattice, template: 40_sinterC, count: 4, origin: [0, 0, 0.05], spacing: 60 mm, per_row: 2, per_layer: 4,
     velocity: [8, 0, -18], random_orientation: true}
domain: {min: [-0.1, -0.1, -0.1], max: [0.07, 0.2, 0.2]}
output: {interval: 1 ms, vtk: true}
breakage:
  material: ../../../configs/materials/sinter_C.yaml
  classes: [50 mm, 40 mm, 25 mm, 16 mm, 10 mm, 6.3 mm]
  breakable: [{template: 40_sinterC}]
  max_seeds: 6
  seed: 15
  force_velocity: {coefficient: 1673 N s/m, exponent: 0.495}
