# The 5-DOF measuring robot of the reference chapter, Sec. 11.2 (INTERFACE §1).
name: seed5
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0,  d: 252, a: 0,   alpha: 90,  limits: [-170, 170]}
  - {type: R, theta: 90, d: 0,   a: 320, alpha: 0,   limits: [-90, 90]}
  - {type: R, theta: 0,  d: 0,   a: 0,   alpha: 90,  limits: [-120, 120]}
  - {type: R, theta: 0,  d: 330, a: 0,   alpha: -90, limits: [-180, 180]}
  - {type: R, theta: 0,  d: 0,   a: 0,   alpha: 90,  limits: [-120, 120]}
tool: {xyz: [0, 0, 161], rpy: [0, 0, 0]}
measure: axis
