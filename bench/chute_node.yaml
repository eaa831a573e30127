# One chute transfer point (0.8 m onto the baffle, 3 m in all) fed the default plant's sinter A, for the
# MPI farm's speed-up (README, "The MPI farm"): 800 breakable particles in 4 replicates, one round, one
# thread per process, so N ranks run N replicates at a time:
#   mpirun -np 1 build/sintertwin matrices bench/chute_node.yaml --cache /tmp/c1    (1 rank)
#   mpirun -np 2 build/sintertwin matrices bench/chute_node.yaml --cache /tmp/c2    (2 ranks)
name: chute node (MPI farm benchmark)
materials: {sinter_A: ../configs/materials/sinter_A.yaml}
units:
  - {name: src, type: sinter_plant, mass_flow: 300 t/h, temperature: 25 degC,
     psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %, 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}}
  - {name: belt_in, type: belt, feed: src, length: 50 m, speed: 1.6 m/s}
  - name: tp
    type: transfer
    feed: belt_in
    device: {model: chute_baffle, baffle_drop: 0.8 m}
    drop_height: 3 m
    surface: conveyor_belt
    matrix: {source: dem, particles: 800, replicates: 4, precision: 0, threads: 1}
  - {name: belt_out, type: belt, feed: tp, length: 50 m, speed: 2 m/s}
  - {name: bf, type: blast_furnace, feed: belt_out, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}
  - {name: rf, type: return_fines, feed: bf.undersize}
