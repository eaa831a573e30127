# expect: 3:1 did you mean 'units'
name: bad
unit: []
materials: {sinter_A: ../../configs/materials/sinter_A.yaml}
