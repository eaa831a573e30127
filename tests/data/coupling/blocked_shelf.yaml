# A transfer point that cannot pass its flow: a baffle plate 80 deg from the vertical is a shelf, the sinter
# comes to rest on it (sinter-steel friction 0.84 is above tan 10 deg). Its DEM matrix is refused as a
# blockage, with the location of the node; the MPI farm test checks every rank stops and nothing is written.
name: DEM blocked chute (test)
materials: {sinter_A: ../../../configs/materials/sinter_A.yaml}
units:
  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {25 mm: 100 %}}
  - name: tp
    type: transfer
    feed: src
    device: {model: chute_baffle, baffle_drop: 0.3 m, baffle_angle: 80 deg}
    drop_height: 2 m
    surface: conveyor_belt
    matrix: {source: dem, particles: 10, replicates: 2, precision: 0, hold_time: 0.3 s, retained_limit: 0, calibration_impacts: 20}
  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}
  - {name: rf, type: return_fines, feed: bf.undersize}
