# A UR5-type arm (Universal Robots' published standard D&H): joints 2, 3 and 4 are
# parallel.
name: ur5
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 89.159, a: 0,      alpha: 90,  limits: [-360, 360]}
  - {type: R, theta: 0, d: 0,      a: -425,   alpha: 0,   limits: [-360, 360]}
  - {type: R, theta: 0, d: 0,      a: -392.25, alpha: 0,  limits: [-360, 360]}
  - {type: R, theta: 0, d: 109.15, a: 0,      alpha: 90,  limits: [-360, 360]}
  - {type: R, theta: 0, d: 94.65,  a: 0,      alpha: -90, limits: [-360, 360]}
  - {type: R, theta: 0, d: 82.3,   a: 0,      alpha: 0,   limits: [-360, 360]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
measure: pose
