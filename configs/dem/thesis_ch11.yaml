# Materials and pairs of the thesis's conveying-test simulations (chapter 11, FlowScrape validation):
# Table 11.3 (sinter B 31.5-50 mm, steel, FlowScrape liner, conveyor belt) and Table 11.4.
# As printed, Table 11.3 gives steel a shear modulus of 21000 MPa here (Table 10.1: 210000 MPa); the
# value is kept as printed, since it sets the sinter-steel stiffness of those runs (E* is dominated by
# the sinter's 10 MPa either way: 21000 against 210000 MPa changes k_n by 0.05 %).
description: thesis Tables 11.3 and 11.4 (sinter B, conveying tests, polyhedral particles)
materials:
  - {name: sinter_B, density: 1908 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 21000 MPa, poisson: 0.25}
  - {name: flowscrape, density: 1400 kg/m3, shear_modulus: 7600 MPa, poisson: 0.5}
  - {name: conveyor_belt, density: 1400 kg/m3, shear_modulus: 7600 MPa, poisson: 0.5}
interactions:
  - {pair: [sinter_B, sinter_B], restitution: 0.75, static_friction: 0.62, rolling_friction: 0.5}
  - {pair: [sinter_B, steel], restitution: 0.43, static_friction: 0.839, rolling_friction: 0.5}
  - {pair: [sinter_B, flowscrape], restitution: 0.49, static_friction: 0.7, rolling_friction: 0.5}
  - {pair: [sinter_B, conveyor_belt], restitution: 0.4, static_friction: 0.7, rolling_friction: 0.5}
