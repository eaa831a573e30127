# Conveying trials: the FlowScrape against a conventional chute (sections 7.2, 11.2 and 11.3)
#
# What is simulated and why: the thesis's validation of its breakage model on the chair's conveying
# circuit. Sinter B 31.5-50 mm (as the vibrating sorter found it before the trials: Tables 11.1 and 11.5,
# the classes under 16 mm excluded) is carried at 1.5 m/s and transferred over a total drop of 1.6 m, by
# the FlowScrape (a dynamic chute: chains running at belt speed) or by a conventional chute (a steel baffle
# plate, then the belt). The measured result: 50 % less fines with the FlowScrape (section 7.2).
#
# As the thesis ran it: three replicates of 2773 breakable particles per device (8319 in all), the
# breakable bodies of the upper class edges 25, 40 and 50 mm with breakage levels L = 1, 2, 3 (section
# 10.7: levels 0 = fragments of 16 mm or coarser break again), contact parameters of Tables 11.3/11.4
# (configs/dem/thesis_ch11.yaml, the default of the dem source), force-velocity slopes calibrated on the
# same bodies (eq. 10.3, the source's calibration).
#
# Differences, stated: the breakable bodies are the source's UV-sphere polyhedra (mesh 8 x 8), not the
# thesis's scanned-shape bodies of Figure 10.10 (whose data are lost), and one body per class instead of
# the seven particles of Table 11.2; the replacement probabilities are those of configs/materials/
# sinter_B.yaml (fitted in the spirit of Figure 11.5's linear fits up to 110 J/kg, see that file).
#
# Run:  sintertwin study configs/studies/conveying.yaml        (about 10 minutes on 2 cores, then cached)
title: "Conveying trials: FlowScrape against a conventional chute (sinter B 31.5-50 mm, 1.6 m, 1.5 m/s)"
sections: "7.2, 11.2, 11.3 (Tables 11.1-11.6); Figures 7.7, 11.7, 11.9"
description: >-
  Sinter B 31.5-50 mm on a belt at 1.5 m/s through a FlowScrape or a conventional chute (1.6 m total drop)
  onto a belt at 1.5 m/s; three replicates of 2773 breakable polyhedra per device, breakage levels of section
  10.7, Tables 11.3/11.4; each device fed the PSD measured before its own trials.
discussion: >-
  The FlowScrape breaks far less than the chute, as the trials showed: 0.58 +- 0.17 % of the feed left its class
  against 8.1 +- 0.6 % (38 against 580 breakages in 8805 and 8784 fed particles). The fines cannot test the
  thesis's 50 %: both devices make almost none (0.000 and 0.018 +- 0.030 %), so the ratio is unbounded. The likely
  reasons: the breakage function of configs/materials/sinter_B.yaml (plausible parameters, not fitted: Figure
  6.36's data are lost) makes nearly no fines at the 5-20 J/kg of a 1.6 m transfer (the analytic model says 0.02 %
  for the chute too), and the thesis names abrasion among the particles as a relevant source of the trials'
  fines, which a volume-breakage model does not represent. Fitting sinter B's fines to impact tests
  (sintertwin fit-material) is what would make the ratio testable.
flowsheet: conveying_trial.yaml
node: transfer
replicates: 3
matrix: {particles: 8319, levels: 0, calibration_bodies: 1}
options:
  - label: FlowScrape
    doc: dynamic transfer chute, fed Table 11.1's PSD
    set:
      - "transfer.device={model: dynamic_chute, entry_drop: 0.3 m, exit_drop: 0.1 m}"
      - "feed.psd={50 mm: 9.9 %, 40 mm: 74.9 %, 25 mm: 15.2 %, 16 mm: 0 %, 10 mm: 0 %, 6.3 mm: 0 %}"
  - label: chute
    doc: conventional chute with a steel baffle plate, fed Table 11.5's PSD
    set:
      - "transfer.device={model: chute_baffle, baffle_drop: 0.4 m, baffle_angle: 20 deg}"
      - "feed.psd={50 mm: 11.5 %, 40 mm: 70.3 %, 25 mm: 18.2 %, 16 mm: 0 %, 10 mm: 0 %, 6.3 mm: 0 %}"
baseline: chute
reference: thesis_reference.yaml
reference_key: conveying
