# Sinter A (chapters 5 and 6 of the reference thesis): sinter plant product, fractions <6.3 ... >50 mm.
#
# Where the numbers come from
# - density 3717 kg/m3 (specific weight) and bulk density 1642 kg/m3: section 5.2.
# - breakage_threshold: Table 6.1, "no breakage" column, E_cs = E_c / m0 per fraction, at the passing size:
#     6.3-10: 0.010 J / 0.6 g = 16.7 J/kg;  10-16: 0.015 J / 2.8 g = 5.36 J/kg;  16-25: 0.025 J / 15.2 g = 1.64 J/kg;
#     25-40: 0.025 J / 42.2 g = 0.59 J/kg;  40-50: 0.035 J / 116.3 g = 0.30 J/kg;  >50: 0.045 J / 301 g = 0.15 J/kg.
# - breakage_function: the general return-fines curve (eq. 6.6 over E_cs/x^2, Figure 6.41) is a figure
#   whose data are lost. The parameters below are a documented, plausible set chosen to agree with the
#   text: power 1 gives a curve that rises from zero energy without a turning point above it (sinter A's
#   per-fraction fits have E_t close to 0, section 6.5.2), smaller fractions give more relative fines
#   (the 1/x^2 size factor), and the default plant's blast-furnace screen then returns about 6 % of its
#   feed (the EU average of section 2.3). They are NOT fitted to measurements; calibrate them with
#   `sintertwin fit-material` (issue 5) when test data exist.
# - probability: Weibull (section 6.5.3 found it slightly better than lognormal for sinter A); plausible
#   parameters, larger particles break more easily (25-40 mm most fragile, section 6.5.3).
# - surfaces: sinter bed 0.34 (66 % less degradation than steel, section 2.4.3); conveyor belt 0.92 and
#   rubber 0.8 from the coal data of section 2.4.3 (9 % fewer fines on a conveyor surface) - plausible.
# - temperature_effect: fines grow linearly with temperature (Figure 2.14); slope chosen plausibly.
# - continuous: first-order kinetics with the logarithmic time trend of section 2.4.8; cushioning from
#   Fagerberg and Sandberg (30 % fines reduce degradation by 40 %: c = 0.4 / 0.3 = 1.33, section 2.4.2).
#   The reference rate is plausible, not measured.
name: sinter_A
description: "sinter A, thesis chapters 5-6; fines curve and rates plausible (see comments)"
density: 3717 kg/m3
bulk_density: 1642 kg/m3
breakage_threshold:
  passing_size: [10 mm, 16 mm, 25 mm, 40 mm, 50 mm, 100 mm]
  min_energy: [16.7 J/kg, 5.36 J/kg, 1.64 J/kg, 0.59 J/kg, 0.30 J/kg, 0.15 J/kg]
breakage_function:
  model: logistic_fines
  initial_fines: 0 %
  final_fines: 60 %
  turning_point: 3 J/kg/mm2
  power: 1.0
  progeny_exponent: 1.0
  fines_exponent: 0.7
  probability:
    model: weibull
    characteristic_energy: 60 J/kg
    shape: 1.2
    reference_size: 40 mm
    size_exponent: 1.0
surfaces:
  steel: 1.0
  sinter_bed: 0.34
  conveyor_belt: 0.92
  rubber: 0.8
temperature_effect:
  reference_temperature: 25 degC
  per_kelvin: 0.0008 1/K
continuous:
  rate: 2e-5 1/s
  reference_size: 40 mm
  size_exponent: 1.0
  log_time: 60 s
  cushioning: 1.33
  abrasion_share: 0.7
