# expect: 16:11 a wall mesh without defects
# A chute plate from CAD with a flipped, a degenerate and a duplicate triangle: the error names the
# file key, each defect by its triangle's index in the STL, and the way out ('defects: repair').
name: bad_wall_mesh
duration: 1 ms
time_step: 5e-6 s
max_speed: 10 m/s
parameters: ../../../configs/dem/thesis_ch10.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: sphere, diameter: 40 mm}}
walls:
  - {name: floor, type: plane, material: steel, point: [0, 0, -1], normal: [0, 0, 1]}
  - name: chute
    type: stl
    material: steel
    file: ../shape/wall_repairable.stl
output: {vtk: false}
