# One cycle of a sinter bunker (sections 12.1-12.2): 300 t/h of sinter A (Table 6.4) fill the bunker to
# 350 t in 70 minutes, then the blast furnace draws 300 t/h until it is empty. The bunker's discharge PSD
# drifts over the cycle because the heap formed in filling segregates (the overrun takes the coarse
# particles to the rim, the core flow discharges the fine centre first): the bunker's segregation profile
# comes from the DEM of its filling (segregation: dem) and of its discharge through the outlet.
#
# Run:  sintertwin run configs/plant/bunker_cycle.yaml --hours 2.5
#       sintertwin run configs/plant/bunker_cycle.yaml --hours 2.5 --set bunker.segregation.turbine=true
# and compare the series bunker.discharge_*mm_pct of results/bunker_cycle/timeseries.csv. The defaults (2 x 4000
# spheres, a 0.35 m square model) run in minutes but are too narrow to segregate as the plant's bunker; a slice
# as wide (in coarse spheres) as the thesis's bunker shows the fine core first and the coarse rim last (README,
# about an hour on 2 cores):
#       sintertwin run configs/plant/bunker_cycle.yaml --hours 2.5 --set bunker.segregation.particles=15000
#         --set bunker.segregation.replicates=1 --set bunker.segregation.fill_time=24
#         --set bunker.segregation.slice=3 --set bunker.segregation.stream_width=1
# (with --set bunker.segregation.turbine=true as well, the same slice through the turbine: not flattened, README).
# --set bunker.segregation.belt_layer=stratified feeds the belt's stream sorted by size (coarse on top, thrown
# farther off the head pulley: the belt's own segregation of section 12.1) instead of mixed.
name: Bunker cycle (filling and discharge, sinter A, 300 t/h)
description: sinter plant -> bunker belt -> bunker (segregation from the DEM of its filling) -> blast furnace
size_classes:
  edges: [0 mm, 6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm, 50 mm, 100 mm]
  return_fines_cut: 6.3 mm
materials:
  sinter_A: ../materials/sinter_A.yaml
dynamic:
  output_interval: 2 min
units:
  - name: sinter_plant
    type: sinter_plant
    mass_flow: 300 t/h
    temperature: 25 degC
    psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %, 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}  # Table 6.4
    schedule:
      - {at: 70 min, mass_flow: 0 t/h}

  - name: bunker_belt
    type: belt
    feed: sinter_plant
    length: 20 m
    speed: 2 m/s
    degradation_intensity: 0

  - name: bunker
    type: bunker
    feed: bunker_belt
    capacity: 350 t
    cross_section: 25 m2
    initial_level: 0.001
    degradation_intensity: 0
    discharge_schedule:
      - {at: 0 h, discharge_rate: 0 t/h}
      - {at: 71 min, discharge_rate: 300 t/h}
    segregation: {source: dem, particles: 4000, replicates: 2}

  - name: blast_furnace
    type: blast_furnace
    feed: bunker.out
    aperture: 6.3 mm
    partition: sharp
    degradation_intensity: 0

  - name: return_fines
    type: return_fines
    feed: blast_furnace.undersize
