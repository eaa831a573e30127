# The impact test of Figure 10.4 with breakage on (section 10.8): 40 mm sinter C UV-sphere polyhedra
# (18 x 18, 47 g, eq. 10.2) on a steel plate, Hooke contacts with Tables 10.1 and 10.2. The program
# examples/impact_breakage/impact_breakage.cpp places the particles (5, 10, 15 m/s); this file holds the
# materials, the plate and the breakage model.
#
# The replacement probabilities are generated from sinter C's breakage function (configs/materials/
# sinter_C.yaml, plausible parameters: Figure 6.40's data are lost); a of eq. 10.3 comes from
# force_calibration.yaml, written by
#   ./build/sintertwin calibrate-force examples/impact_breakage/impact_breakage.yaml \
#       --out examples/impact_breakage/force_calibration.yaml
# (our engine's polyhedron contact peaks higher than ThreeParticle's: a = 530 N s/m for the 47 g sphere
# against the thesis's 367, so the thesis's value would overstate every E_cs about twofold).
name: impact_breakage
duration: 8 ms
time_step: 5e-6 s
max_speed: 15 m/s
seed: 1
contact_model: {elastic: hooke, damping: {model: restitution, calibration: exact}, tangential: coulomb_spring, rolling: cdt}
parameters: ../../configs/dem/thesis_ch10.yaml   # Tables 10.1 and 10.2
templates:
  - {name: 40_sinterC, material: sinter_C, shape: {type: uv_sphere, diameter: 40 mm, n_phi: 18, n_theta: 18}, mass: 47 g}
walls:
  - {name: plate, type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
output: {interval: 1 ms, vtk: false}
breakage:
  material: ../../configs/materials/sinter_C.yaml
  classes: [40 mm, 25 mm, 16 mm, 10 mm, 6.3 mm]   # 25-40 mm parents; fines < 6.3 mm
  breakable: [{template: 40_sinterC}]
  levels: 2             # the 25 mm fragments break again (a jump to 16 mm is a compound of two steps)
  seeds_per_level: 2
  max_seeds: 6          # finer fragments are represented by 6 per pattern (the thesis's "6 mm" fines)
  delay: 50             # steps (sinter C, section 10.8.2)
  seed: 7
  calibration: force_calibration.yaml
  cache: ../../results/impact_breakage/patterns.h5
