# An all-prismatic gantry (PPP): axes along the measurement frame's x, y and z.
name: gantry
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [100, 200, 300], rpy: [0, 90, 0]}
joints:
  - {type: P, theta: 0,   d: 0, a: 0, alpha: -90, limits: [0, 1200]}
  - {type: P, theta: -90, d: 0, a: 0, alpha: 90,  limits: [0, 800]}
  - {type: P, theta: 0,   d: 0, a: 0, alpha: 0,   limits: [-400, 0]}
tool: {xyz: [50, -30, -80], rpy: [0, 0, 0]}
measure: pose
