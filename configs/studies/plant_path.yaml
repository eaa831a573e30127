# The default sinter path (configs/plant/default.yaml) with its bunker inlet as a transfer point of its
# own, for the plant study plant.yaml: `bunker_inlet` takes the stream from belt_4 to the bunker. As built
# it is only a name (an identity matrix: nothing breaks there; the bunker's own inlet drop, 2 m above the
# rim plus the empty depth, does the breaking). With the cross-flow turbine of chapter 12 it is the
# turbine (DEM), and the bunker's drop above the rim falls away (the turbine hangs in it).
# Everything else is the default plant, unchanged.
name: Default sinter path with its bunker inlet as a transfer point (300 t/h, sinter A)
description: sinter strand -> hot screen -> cooler -> cold screen -> belts and transfer points -> bunker -> blast furnace
size_classes:
  edges: [0 mm, 6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm, 50 mm, 100 mm]
  return_fines_cut: 6.3 mm
materials:
  sinter_A: ../materials/sinter_A.yaml
transfer_matrix: dem
economics:
  return_fines_cost: 20 EUR/t
  resintering_energy: 2265 MJ/t
  operating_hours: 8000 h
units:
  - name: sinter_plant
    type: sinter_plant
    mass_flow: 300 t/h
    temperature: 650 degC
    psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %, 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}

  - name: hot_crusher_drop
    type: transfer
    feed: sinter_plant
    device: free_drop
    drop_height: 2.0 m
    surface: steel

  - name: hot_screen
    type: screen
    feed: hot_crusher_drop
    aperture: 6.3 mm
    residence_time: 20 s

  - name: cooler
    type: cooler
    feed: hot_screen.oversize
    outlet_temperature: 100 degC
    residence_time: 60 min

  - name: belt_1
    type: belt
    feed: cooler
    length: 120 m
    speed: 1.6 m/s

  - name: tp_1
    type: transfer
    feed: belt_1
    device: {model: chute_baffle, baffle_drop: 0.8 m}
    drop_height: 3.0 m

  - name: cold_screen
    type: screen
    feed: tp_1
    aperture: 6.3 mm

  - name: belt_2
    type: belt
    feed: cold_screen.oversize
    length: 250 m
    speed: 2.0 m/s

  - name: tp_2
    type: transfer
    feed: belt_2
    device: {model: rock_box, outlet_drop: 0.6 m}
    drop_height: 4.0 m

  - name: belt_3
    type: belt
    feed: tp_2
    length: 400 m
    speed: 2.5 m/s
    incline: 12 deg

  - name: tp_3
    type: transfer
    feed: belt_3
    device: free_drop
    drop_height: 1.5 m

  - name: belt_4
    type: belt
    feed: tp_3
    length: 150 m
    speed: 2.5 m/s

  - name: bunker_inlet
    type: transfer
    feed: belt_4
    device: free_drop
    drop_height: 0 m
    matrix: file
    matrix_file: identity_7.csv

  - name: bunker
    type: bunker
    feed: bunker_inlet
    capacity: 600 t
    cross_section: 25 m2
    initial_level: 0.5

  - name: belt_5
    type: belt
    feed: bunker.out
    length: 100 m
    speed: 1.6 m/s

  - name: tp_4
    type: transfer
    feed: belt_5
    device: free_drop
    drop_height: 1.0 m

  - name: blast_furnace
    type: blast_furnace
    feed: tp_4
    aperture: 6.3 mm

  - name: return_fines
    type: return_fines
    feed: [hot_screen.undersize, cold_screen.undersize, blast_furnace.undersize]
