# PUMA 560, standard D&H (Corke's puma560 table), tool flange 56.25 mm past the wrist.
name: puma560
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 672], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 0,      a: 0,     alpha: 90,  limits: [-160, 160]}
  - {type: R, theta: 0, d: 0,      a: 431.8, alpha: 0,   limits: [-225, 45]}
  - {type: R, theta: 0, d: 150.05, a: 20.3,  alpha: -90, limits: [-45, 225]}
  - {type: R, theta: 0, d: 431.8,  a: 0,     alpha: 90,  limits: [-110, 170]}
  - {type: R, theta: 0, d: 0,      a: 0,     alpha: -90, limits: [-100, 100]}
  - {type: R, theta: 0, d: 56.25,  a: 0,     alpha: 0,   limits: [-266, 266]}
tool: {xyz: [0, 0, 100], rpy: [0, 0, 0]}
measure: pose
