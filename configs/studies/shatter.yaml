# The shatter test (section 11.1): the breakage model against the material's impact tests
#
# What is simulated and why: the thesis's first validation of its breakage model. 7.5 kg of sinter C
# 25-40 mm (160 particles of 47 g) fall 3.8 m (37.3 J/kg) onto a steel plate; because 160 particles
# scatter, the thesis ran 25 simulations and used their mean, and found that no significant change of the
# result occurs over 3000 particles (Figure 11.4).
#
# As the thesis ran it: the 18 x 18 UV-sphere polyhedra of 40 mm (Figure 10.4), Tables 10.1/10.2
# (configs/dem/thesis_ch10.yaml), one breakage level, 25 replicates of 160 particles.
#
# What stands in for the lost figures: the tests' PSD after the drop (Figure 11.3) is lost, so our PSD is
# put beside the material's own table at 37.3 J/kg, the analytic model of the same drop (the breakage
# function of configs/materials/sinter_C.yaml, from which the DEM's replacement probabilities come too),
# and the convergence of Figure 11.4 is measured against it and against the final mean.
#
# Run:  sintertwin study configs/studies/shatter.yaml
title: "Shatter test: sinter C 25-40 mm, 3.8 m onto steel, 25 x 160 particles"
sections: "11.1 (Tables 10.1, 10.2); Figures 11.3, 11.4"
description: >-
  7.5 kg of sinter C 25-40 mm (160 bodies of 40 mm, 18 x 18 UV-sphere polyhedra) fall 3.8 m onto a steel plate,
  25 replicates; the fragment size distribution after the drop against the material's table at 37.3 J/kg and its
  convergence with the number of particles.
discussion: >-
  The fines after the drop (0.40 +- 0.25 %) agree with the material's table at 37.3 J/kg (0.455 %). The coarse class
  loses less than the table says (17.5 +- 3.2 % against 20.8 %): each body's impact is judged by its peak force
  (eq. 10.3) at a random orientation of the polyhedron, and the stream is collected after its impacts on the plate
  instead of piling up as the column did, so impacts on the heap are missing. The cumulative mean is within 1 %^2 of
  its final value from 2240 particles on, below the thesis's 3000; against the table the deviation levels off at
  15 to 20 %^2, the systematic difference above, as the thesis's Figure 11.4 levels off at a constant deviation from
  its tests.
flowsheet: shatter_drop.yaml
node: drop
replicates: 25
analytic: true
matrix: {particles: 4000, mesh: 18, parameters: ../dem/thesis_ch10.yaml, bulk_material: sinter_C, stream_width: 0.25 m}
options:
  - {label: 3.8 m, doc: the drop apparatus}
reference: thesis_reference.yaml
reference_key: shatter
