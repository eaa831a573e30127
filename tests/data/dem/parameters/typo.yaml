description: a parameter file with a misspelt key in its second material
materials:
  - {name: sinter_C, density: 1455 kg/m3, shear_modulus: 10 MPa, poisson: 0.25}
  - {name: steel, density: 7850 kg/m3, shear_modulos: 210000 MPa}
interactions:
  - {pair: [sinter_C, steel], restitution: 0.43, static_friction: 0.839}
