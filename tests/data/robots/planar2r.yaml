# A planar 2R arm: both axes parallel to the measurement frame's z.
name: planar2r
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 0, a: 700, alpha: 0, limits: [-170, 170]}
  - {type: R, theta: 0, d: 0, a: 400, alpha: 0, limits: [-170, 170]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
measure: pose
