# Bunker filling through the cross-flow turbine (section 12.4): fines, torque and power against speed
#
# What is simulated and why: the cross-flow turbine above a sinter bunker mixes the stream (against
# segregation, best at 5 rpm) and can recover energy (best at 30-40 rpm), but its blades add impacts. The
# thesis compared the drop onto the pile peak without the turbine against the turbine at 5, 10, 20, 30, 40
# and 50 rpm, 300 t/h of sinter A with the PSD of Table 6.4 (section 12.4.1), and found about 1 % more
# fines at 5 rpm, 0.5 % less at 30 rpm, the least fines at 30 rpm and the most power at 30-40 rpm
# (section 12.4.4).
#
# As the thesis ran it: the breakable bodies of 16, 25 and 40 mm with L = 1, 2, 3 (section 12.4.2: levels
# 0 = fragments of 16 mm or coarser break again), the turbine's ten curved blades around a hollow centre
# (the `cross_flow_turbine` scene), the stream of 300 t/h, three replicates per speed.
#
# Differences, stated: the classes under 10 mm are not simulated (the thesis simulated them as spheres,
# for the damping bed they form on the blades); the 50 and 100 mm classes are fed as breakable bodies of
# their upper edge (the thesis: unbreakable spheres of 50 and 100 mm); 1800 breakable particles per speed
# (the thesis: 160,512 particles, 122.9 kg, fines included); the contact parameters are Tables 11.3/11.4
# (configs/dem/thesis_ch11.yaml: Tables 12.1/12.2 differ in the sinter densities by fraction and the soft
# collecting box; here the stream falls 0.3 m from the turbine onto the bulk material's bed, and up to 5 %
# of the fed mass may rest in the turbine at the end: retained_limit); the replacement probabilities are those of configs/materials/sinter_A.yaml, not the
# piecewise-linear fits of Figures 12.11-12.13 (lost); abrasion, which the thesis names as the main
# source of the turbine's fines (section 12.4.4), is not modelled by the breakage model.
#
# Six replicates of 330 particles (1968 fed per speed): with three of 300 (2026-12-22) the 95 % intervals of the
# fines differences (+-0.95 % at 5 rpm) held both the thesis's figures and no effect; six of 330 narrow them
# to +-0.23 %.
#
# Run:  sintertwin study configs/studies/turbine.yaml        (about 26 minutes on 2 cores, then cached)
title: "Bunker filling through a cross-flow turbine: fines, torque and power against speed (sinter A, 300 t/h)"
sections: "12.3, 12.4 (Tables 6.4, 12.1-12.3); Figures 12.14-12.16"
description: >-
  300 t/h of sinter A (Table 6.4) into a bunker: the drop onto the pile peak without a turbine (1.7 m), or
  0.5 m onto the blades of a 1.2 m cross-flow turbine at 5 to 50 rpm and from it 0.3 m onto the bed; breakable bodies
  of 16 mm and up with breakage levels of section 12.4.2, six replicates of 330 breakable particles per option.
discussion: >-
  The power output (peak smoothed torque times speed) is largest at 40 and 30 rpm (199 W and 169 W, against 47 W at
  5 rpm, 158 W at 20 rpm and 157 W at 50 rpm), as the thesis found; at 50 rpm the blades drive the stream on
  average (mean torque below zero). The fines made are small at every speed (0.03 to 0.16 % of the feed), and six
  replicates of 330 particles tell that the turbine changes them by less than the thesis reports: +0.07 +- 0.23 % at
  5 rpm (the thesis: about +1 %) and +0.05 +- 0.23 % at 30 rpm (the thesis: -0.5 %), so both disagree; the least
  fines are at 50 rpm here, not apart from 30 rpm (inconclusive). The likely reasons: the breakage function of
  configs/materials/sinter_A.yaml makes few fines at the energies of a 1.7 m drop or of the blades (the share of the
  feed broken out of its class is 3.5 to 4.4 % with or without the turbine), abrasion (the thesis's main source of
  the turbine's fines, section 12.4.4) is not modelled, and the fines and the 6.3-10 mm class that form the damping
  bed on the blades are not simulated. The build took 1530 s on 2 cores, run alone.
flowsheet: bunker_filling.yaml
node: bunker_inlet
replicates: 6
matrix: {particles: 1800, levels: 0, retained_limit: 0.05}
options:
  - {label: no turbine, doc: the drop onto the pile peak, set: ["bunker_inlet.device=free_drop", "bunker_inlet.drop_height=1.7 m"]}
  - {label: 5 rpm, set: ["bunker_inlet.device={model: cross_flow_turbine, rotational_speed: 5 rpm}", "bunker_inlet.drop_height=2.0 m"]}
  - {label: 10 rpm, set: ["bunker_inlet.device={model: cross_flow_turbine, rotational_speed: 10 rpm}", "bunker_inlet.drop_height=2.0 m"]}
  - {label: 20 rpm, set: ["bunker_inlet.device={model: cross_flow_turbine, rotational_speed: 20 rpm}", "bunker_inlet.drop_height=2.0 m"]}
  - {label: 30 rpm, set: ["bunker_inlet.device={model: cross_flow_turbine, rotational_speed: 30 rpm}", "bunker_inlet.drop_height=2.0 m"]}
  - {label: 40 rpm, set: ["bunker_inlet.device={model: cross_flow_turbine, rotational_speed: 40 rpm}", "bunker_inlet.drop_height=2.0 m"]}
  - {label: 50 rpm, set: ["bunker_inlet.device={model: cross_flow_turbine, rotational_speed: 50 rpm}", "bunker_inlet.drop_height=2.0 m"]}
baseline: no turbine
reference: thesis_reference.yaml
reference_key: turbine
