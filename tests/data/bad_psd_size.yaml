# expect: 5:77 the passing (upper) size of a flowsheet class
name: bad
materials: {sinter_A: ../../configs/materials/sinter_A.yaml}
units:
  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {100 mm: 50 %, 45 mm: 50 %}}
