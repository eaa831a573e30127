# The shatter test of section 11.1 as a flowsheet: sinter C 25-40 mm released through the drop apparatus's
# quick-opening flap (0.25 m wide) falls 3.8 m onto a steel plate, then a sieve analysis. The study
# shatter.yaml runs it with 25 replicates of 160 particles (7.5 kg), as the thesis did.
#
# Plausible values where the thesis gives none (stated): the flap empties 7.5 kg in about 0.2 s (37.5 kg/s,
# 135 t/h), so the stream lands particle on particle as the column did; the sample leaves the flap at rest
# (the shortest belt speed a belt unit takes, 0.05 m/s, stands in for the flap).
name: Shatter test, section 11.1 (sinter C 25-40 mm, 3.8 m onto steel)
size_classes:
  edges: [0 mm, 6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm]
  return_fines_cut: 6.3 mm
materials:
  sinter_C: ../materials/sinter_C.yaml
units:
  - name: sample
    type: sinter_plant
    mass_flow: 135 t/h
    temperature: 25 degC
    psd: {40 mm: 100 %, 25 mm: 0 %, 16 mm: 0 %, 10 mm: 0 %, 6.3 mm: 0 %}

  - name: flap
    type: belt
    feed: sample
    length: 0.1 m
    speed: 0.05 m/s
    degradation_intensity: 0

  - name: drop
    type: transfer
    feed: flap
    device: free_drop
    drop_height: 3.8 m
    surface: steel
    matrix: dem

  - name: sieve_analysis
    type: blast_furnace
    feed: drop
    aperture: 6.3 mm
    partition: sharp
    degradation_intensity: 0

  - name: fines
    type: return_fines
    feed: sieve_analysis.undersize
