# The chair's conveying circuit of section 7.2 as a flowsheet: sinter B 31.5-50 mm on a 400 mm belt at
# 1.5 m/s through one transfer point with a total drop of 1.6 m onto the next belt at 1.5 m/s, then a
# sieve analysis (the sink screens at 6.3 mm). The study conveying.yaml puts a FlowScrape or a
# conventional chute at `transfer` and feeds each the PSD measured before its trials (Tables 11.1, 11.5).
#
# Plausible values where the thesis gives none (stated):
# - mass flow 15 t/h: the 10 kg samples were spread by hand on the belt so that no particles overlapped,
#   a single layer of about 20 kg/m2 on about half of the belt's width at 1.5 m/s (the thesis: "the same
#   mass flow as in the experiments", not given in numbers);
# - the belts do not degrade the sample (degradation_intensity 0): the trial measures the transfer; the
#   0.5 m drop into the plastic trough at the end of the receiving belt was the same for both devices and
#   is left out.
name: Conveying trial, section 7.2 (sinter B 31.5-50 mm)
size_classes:
  edges: [0 mm, 6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm, 50 mm]
  return_fines_cut: 6.3 mm
materials:
  sinter_B: ../materials/sinter_B.yaml
units:
  - name: feed
    type: sinter_plant
    mass_flow: 15 t/h
    temperature: 25 degC
    psd: {50 mm: 9.9 %, 40 mm: 74.9 %, 25 mm: 15.2 %, 16 mm: 0 %, 10 mm: 0 %, 6.3 mm: 0 %}   # Table 11.1, fines excluded

  - name: discharging_belt
    type: belt
    feed: feed
    length: 10 m
    speed: 1.5 m/s
    degradation_intensity: 0

  - name: transfer
    type: transfer
    feed: discharging_belt
    device: {model: chute_baffle, baffle_drop: 0.4 m, baffle_angle: 20 deg}
    drop_height: 1.6 m
    surface: conveyor_belt
    matrix: dem

  - name: receiving_belt
    type: belt
    feed: transfer
    length: 10 m
    speed: 1.5 m/s
    degradation_intensity: 0

  - name: sieve_analysis
    type: blast_furnace
    feed: receiving_belt
    aperture: 6.3 mm
    partition: sharp
    degradation_intensity: 0          # a sieve analysis, not a screen deck that grinds

  - name: fines
    type: return_fines
    feed: sieve_analysis.undersize
