# expect: 4:10 valid YAML
name: bad
units: [ {name: a
materials: x
