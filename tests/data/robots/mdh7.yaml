# A 7-DOF arm in modified (Craig) D&H, the Franka Emika Panda's published table, with
# a base away from the measurement frame and a tilted tool.
name: mdh7
units: {length: m, angle: deg}
convention: mdh
base: {xyz: [0.4, -0.2, 0.05], rpy: [1, -2, 30]}
joints:
  - {type: R, theta: 0, d: 0.333, a: 0,       alpha: 0,   limits: [-166, 166]}
  - {type: R, theta: 0, d: 0,     a: 0,       alpha: -90, limits: [-101, 101]}
  - {type: R, theta: 0, d: 0.316, a: 0,       alpha: 90,  limits: [-166, 166]}
  - {type: R, theta: 0, d: 0,     a: 0.0825,  alpha: 90,  limits: [-176, -4]}
  - {type: R, theta: 0, d: 0.384, a: -0.0825, alpha: -90, limits: [-166, 166]}
  - {type: R, theta: 0, d: 0,     a: 0,       alpha: 90,  limits: [-1, 215]}
  - {type: R, theta: 0, d: 0,     a: 0.088,   alpha: 90,  limits: [-166, 166]}
tool: {xyz: [0.01, 0.02, 0.207], rpy: [0, 0, -45]}
measure: pose
