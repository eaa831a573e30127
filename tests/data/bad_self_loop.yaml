# expect: 10:34 a loop without a source: l1
# A unit fed by itself (issue 13): refused with the cycle named, like a loop of two units.
name: loop
materials: {sinter_A: ../../configs/materials/sinter_A.yaml}
units:
  - {name: src, type: sinter_plant, mass_flow: 300 t/h, psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %, 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}}
  - {name: b1, type: belt, feed: src, length: 50 m, speed: 1.6 m/s}
  - {name: bf, type: blast_furnace, feed: b1, aperture: 6.3 mm}
  - {name: rf, type: return_fines, feed: bf.undersize}
  - {name: l1, type: belt, feed: l1, length: 50 m, speed: 1.6 m/s}
