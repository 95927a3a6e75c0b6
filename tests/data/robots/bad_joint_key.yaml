# A description with a mistake: joint 2 has a key the format does not know ("offset"
# instead of "theta"). rcal must refuse it naming this file and line 9.
name: bad-joint-key
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 252, a: 0, alpha: 90}
  - {type: R, offset: 90, d: 0, a: 320, alpha: 0}
tool: {xyz: [0, 0, 161], rpy: [0, 0, 0]}
measure: axis
