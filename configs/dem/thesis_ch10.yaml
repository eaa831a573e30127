# Materials and pairs of the thesis's breakage simulations with polyhedral particles (chapter 10):
# Table 10.1 (sinter C 40 mm, steel) and Table 10.2 (restitution, static and rolling friction).
# The sinter-sinter static friction 0.62 and the rolling friction 0.5 were calibrated there on a 24 deg
# angle of repose with polyhedra and the Hooke law (section 10.3). Use with  parameters: FILE.
description: thesis Tables 10.1 and 10.2 (sinter C, polyhedral particles, Hooke)
materials:
  - {name: sinter_C, density: 1455 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 210000 MPa, poisson: 0.25}
interactions:
  - {pair: [sinter_C, sinter_C], restitution: 0.75, static_friction: 0.62, rolling_friction: 0.5}
  - {pair: [sinter_C, steel], restitution: 0.43, static_friction: 0.839, rolling_friction: 0.5}
