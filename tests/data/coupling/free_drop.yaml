# A transfer point resolved by the DEM: sinter A dropped 3 m onto a steel plate, 24 breakable particles in
# two replicates (a test size: a real matrix takes the default 3000). Run:
#   sintertwin matrices tests/data/coupling/free_drop.yaml --cache /tmp/dem-cache
name: DEM free drop (test)
materials: {sinter_A: ../../../configs/materials/sinter_A.yaml}
units:
  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {50 mm: 30 %, 40 mm: 30 %, 25 mm: 40 %}}
  - name: tp
    type: transfer
    feed: src
    device: free_drop
    drop_height: 3 m
    surface: steel
    matrix: {source: dem, particles: 24, replicates: 2, precision: 0, calibration_impacts: 20}
  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}
  - {name: rf, type: return_fines, feed: bf.undersize}
