# expect: 4:13 no such file
name: bad
duration: 1 ms
parameters: no_such_parameters.yaml
time_step: 5e-6 s
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm}}
