# The SCARA of scara.yaml measured by its tool point alone, with that point on joint
# 4's axis: joint 4 cannot move it, so this geometry cannot identify the complete
# model (rcal model names the lost parameters).
name: scara-on-axis
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 400, a: 350, alpha: 0, limits: [-160, 160]}
  - {type: R, theta: 0, d: 0,   a: 300, alpha: 0, limits: [-150, 150]}
  - {type: P, theta: 0, d: 0,   a: 0,   alpha: 0, limits: [-200, 0]}
  - {type: R, theta: 0, d: 0,   a: 0,   alpha: 0, limits: [-360, 360]}
tool: {xyz: [0, 0, -120], rpy: [0, 0, 0]}
measure: position
