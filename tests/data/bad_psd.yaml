# expect: 5:62 mass fractions that sum to 100 %
name: bad
materials: {sinter_A: ../../configs/materials/sinter_A.yaml}
units:
  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {100 mm: 50 %, 50 mm: 30 %}}
