# A synthetic impact-test series of sinter A, as the automated tester of thesis section 6.3 would
# record it: the fractions 10-16, 16-25 and 25-40 mm (section 6.5) at eight air pressures each,
# 50 shots per level (section 6.4), fragments sorted by the 1D vibrating sorter (section 6.3.4).
# No raw data of the thesis exist; this series is generated from configs/materials/sinter_A.yaml
# with the scatter the thesis reports, so that `sintertwin fit-material` can be checked against the
# parameters that made the data. Generate the CSV beside this file with
#   ./build/sintertwin generate-impact-tests configs/impact_tests/sinter_A_synthetic.yaml \
#       --out configs/impact_tests/sinter_A_synthetic.csv
name: sinter_A_synthetic
seed: 20261213
material: ../materials/sinter_A.yaml
classes: [6.3 mm, 10 mm, 16 mm, 25 mm, 40 mm, 50 mm, 100 mm]
sorting: 1d
shots_per_level: 50
pressure_column: true
fractions:
  # mean initial masses of section 6.5.1
  - {fraction: 10-16 mm, mean_mass: 2.9 g,  velocities: [4 m/s, 6 m/s, 8 m/s, 10 m/s, 12 m/s, 14 m/s, 17 m/s, 20 m/s]}
  - {fraction: 16-25 mm, mean_mass: 10.4 g, velocities: [4 m/s, 6 m/s, 8 m/s, 10 m/s, 12 m/s, 14 m/s, 17 m/s, 20 m/s]}
  - {fraction: 25-40 mm, mean_mass: 36.4 g, velocities: [4 m/s, 6 m/s, 8 m/s, 10 m/s, 12 m/s, 14 m/s, 17 m/s, 20 m/s]}
scatter:
  mass: 0.35                 # the mass scatter within a fraction (section 5.1)
  velocity: 0.2 m/s          # air-cannon scatter at one pressure (Figure 6.12 is lost; plausible)
  fines_concentration: 6     # wide scatter of relative fines (Figures 6.26-6.28), ...
  concentration_exponent: 0.7  # ... wider for smaller particles
  reference_size: 40 mm
  progeny_concentration: 30
  lost_fines: 4 %            # fines not found in box 1 (why eq. 6.4 takes fines by difference)
  invalid_share: 3 %         # shots with a lost large fragment (section 6.4)
  weighing: 0.005 g
