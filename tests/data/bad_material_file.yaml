# expect: 3:23 a readable material file
name: bad
materials: {sinter_A: ../../configs/materials/no_such.yaml}
units: []
