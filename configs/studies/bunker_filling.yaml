# Bunker filling at 300 t/h (sections 12.2 and 12.4) as a flowsheet: the sinter plant's sample of Table 6.4
# (sinter A) on the bunker belt, through the bunker inlet, then a sieve analysis (the sink screens at
# 6.3 mm). The study turbine.yaml puts at `bunker_inlet` either the drop onto the pile peak without a
# turbine or the cross-flow turbine at a rotational speed.
#
# Section 12.4.1's comparison: without the turbine the stream falls onto the pile peak, a bed of the bulk
# material at the height of the turbine's bottom; with it, the stream falls `entry_drop` onto the blades
# and leaves the turbine at that height. So the drop without turbine is entry_drop + diameter
# (0.5 m + 1.2 m: the device's defaults, the thesis gives no dimensions), and the turbine's drop height is
# 0.3 m more: the stream falls 0.3 m from the turbine onto the bed of the bulk material (`sinter_bed`),
# where the thesis collected it in a soft box right under the turbine; with a gap of 0.1 m, bodies of the
# 50-100 mm class jammed between the blades and the bed at 5 rpm (a blockage, measured).
name: Bunker filling through a cross-flow turbine, section 12.4 (sinter A, 300 t/h)
size_classes:
  edges: [0 mm, 6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm, 50 mm, 100 mm]
  return_fines_cut: 6.3 mm
materials:
  sinter_A: ../materials/sinter_A.yaml
units:
  - name: sinter_plant
    type: sinter_plant
    mass_flow: 300 t/h
    temperature: 25 degC
    psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %, 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}  # Table 6.4

  - name: bunker_belt
    type: belt
    feed: sinter_plant
    length: 20 m
    speed: 2 m/s
    degradation_intensity: 0

  - name: bunker_inlet
    type: transfer
    feed: bunker_belt
    device: free_drop
    drop_height: 1.7 m
    surface: sinter_bed
    matrix: dem

  - name: sieve_analysis
    type: blast_furnace
    feed: bunker_inlet
    aperture: 6.3 mm
    partition: sharp
    degradation_intensity: 0          # a sieve analysis, not a screen deck that grinds

  - name: fines
    type: return_fines
    feed: sieve_analysis.undersize
