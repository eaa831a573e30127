# The plant path: which transfer device, where, and does a turbine at the bunker inlet pay?
#
# What is simulated and why: the default sinter path (configs/plant/default.yaml, 300 t/h of sinter A from
# the strand to the blast furnace), its transfer points resolved by the DEM, with each option changing one
# point: the conventional chute at tp_1 replaced by a rock box or a FlowScrape, the rock box at tp_2 by a
# chute or a FlowScrape, and the cross-flow turbine of chapter 12 at the bunker inlet at 30 rpm (energy
# recovery) or 5 rpm (against segregation). The figure that decides is the plant's return fines, with the
# 95 % interval of the forecast (bootstrap draws of every DEM matrix's fed particles, solved through the
# flowsheet); the fines made at the changed point are given with their spread over three replicates.
#
# The thesis has no plant-wide figures to compare with; its device statements are checked by the
# conveying and turbine studies. The matrices of the points an option does not change are the flowsheet's
# own (3000 breakable particles in rounds of 4 replicates, cached); the changed point gets 3 replicates of
# 1000 (`matrix`).
#
# Run:  sintertwin study configs/studies/plant.yaml --cache configs/plant/default.dem-cache
#       (the default plant's cache: the unchanged points are read from it when `make run` built it)
title: "The plant path: transfer devices at tp_1 and tp_2 and a turbine at the bunker inlet (default plant, 300 t/h)"
sections: "2.3, 7, 12 (application)"
description: >-
  The default sinter path with one change per option at tp_1, tp_2 or the bunker inlet; plant return fines with
  their 95 % intervals from the DEM matrices, fines made at the changed point over three replicates.
discussion: >-
  A FlowScrape at tp_1 lowers the plant's return fines from 69.18 [68.22, 70.29] t/h as built to 66.28 [65.63, 66.87]
  t/h (the 95 % intervals apart): it makes 0.04 +- 0.05 % fines of its feed against the chute's 0.72 +- 0.24 %. At tp_2
  a FlowScrape gives 67.88 [67.25, 68.54] t/h, a rock box at tp_1 67.84 [67.09, 68.60]; a chute instead of the rock box
  at tp_2 raises them to 70.72 [69.82, 71.63]. The turbine at the bunker inlet changes the plant's return fines by less
  than the intervals (69.11 at 30 rpm, 69.26 at 5 rpm): its blades break about 3 % of the stream, and it takes the
  drop above the bunker's rim away. At 30 rpm it takes about 90 W on average from the 300 t/h stream (355 W at the peak
  of its smoothed torque), at 5 rpm 17 W. Against the plant as built, by paired bootstrap draws (the matrices the
  options share cancel): FlowScrape at tp_1 -2.90 [-4.04, -2.12] t/h, rock box at tp_1 -1.34 [-2.39, -0.54], FlowScrape
  at tp_2 -1.30 [-2.40, -0.41], chute at tp_2 +1.54 [+0.22, +2.68]; the turbine -0.07 [-1.24, +0.83] (30 rpm) and
  +0.08 [-0.97, +0.93] (5 rpm), not apart from zero.
  The build time above was measured while the machine also compiled and tested code.
flowsheet: plant_path.yaml
node: tp_1
replicates: 3
matrix: {particles: 3000}
options:
  - {label: as built, doc: "chute at tp_1, rock box at tp_2, no turbine", node: tp_1}
  - {label: tp_1 rock box, node: tp_1, set: ["tp_1.device={model: rock_box, outlet_drop: 0.6 m}"]}
  - {label: tp_1 FlowScrape, node: tp_1, set: ["tp_1.device={model: dynamic_chute}"]}
  - {label: tp_2 chute, node: tp_2, set: ["tp_2.device={model: chute_baffle, baffle_drop: 0.8 m}"]}
  - {label: tp_2 FlowScrape, node: tp_2, set: ["tp_2.device={model: dynamic_chute}"]}
  - {label: turbine 30 rpm, node: bunker_inlet,
     set: ["bunker_inlet.device={model: cross_flow_turbine, rotational_speed: 30 rpm}", "bunker_inlet.drop_height=2.0 m",
           "bunker_inlet.surface=sinter_bed", "bunker.drop_above_rim=0 m"]}
  - {label: turbine 5 rpm, node: bunker_inlet,
     set: ["bunker_inlet.device={model: cross_flow_turbine, rotational_speed: 5 rpm}", "bunker_inlet.drop_height=2.0 m",
           "bunker_inlet.surface=sinter_bed", "bunker.drop_above_rim=0 m"]}
baseline: as built
