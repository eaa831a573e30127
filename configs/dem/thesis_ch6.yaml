# Materials and pairs of the thesis's bulk simulations of sinter A with spheres (EDEM, Tables 6.2 and 6.3,
# calibrated in [277] with angle-of-repose and slip tests on the sample of Table 6.4: cone angle 32 deg),
# spheres with capped angular velocity (section 6.4: "rolling friction is irrelevant in this case"). The
# bunker filling of section 12.2 used these parameters. As printed, Table 6.2 gives steel the sinter's
# shear modulus of 9 MPa (a soft wall that lengthens the time step); kept as printed.
description: thesis Tables 6.2 and 6.3 (sinter A, bulk behaviour, spheres with capped angular velocity)
materials:
  - {name: sinter_A, density: 3717 kg/m3, shear_modulus: 9 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulus: 9 MPa, poisson: 0.25}
interactions:
  - {pair: [sinter_A, sinter_A], restitution: 0.5, static_friction: 0.25}
  - {pair: [sinter_A, steel], restitution: 0.5, static_friction: 0.839}
