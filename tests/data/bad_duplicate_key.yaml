# expect: 6:61 first given at
name: bad
materials: {sinter_A: ../../configs/materials/sinter_A.yaml}
units:
  - {name: src, type: sinter_plant, mass_flow: 300 t/h, psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %, 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}}
  - {name: tp, type: transfer, feed: src, drop_height: 3 m, drop_height: 2 m}
