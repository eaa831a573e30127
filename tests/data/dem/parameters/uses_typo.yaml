name: uses_typo
duration: 1 ms
time_step: 5e-6 s
parameters: typo.yaml
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm}}
