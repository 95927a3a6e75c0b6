# A Franka Emika Panda: the Craig (modified D&H) table and joint limits of Franka's
# documentation (frankaemika.github.io/docs/control_parameters.html), the tool at the
# flange (d = 0.107 m): the same arm as panda_urdf.yaml.
name: panda
units: {length: m, angle: rad}
convention: mdh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 0.333, a: 0,       alpha: 0,                    limits: [-2.8973, 2.8973]}
  - {type: R, theta: 0, d: 0,     a: 0,       alpha: -1.5707963267948966,  limits: [-1.7628, 1.7628]}
  - {type: R, theta: 0, d: 0.316, a: 0,       alpha: 1.5707963267948966,   limits: [-2.8973, 2.8973]}
  - {type: R, theta: 0, d: 0,     a: 0.0825,  alpha: 1.5707963267948966,   limits: [-3.0718, -0.0698]}
  - {type: R, theta: 0, d: 0.384, a: -0.0825, alpha: -1.5707963267948966,  limits: [-2.8973, 2.8973]}
  - {type: R, theta: 0, d: 0,     a: 0,       alpha: 1.5707963267948966,   limits: [-0.0175, 3.7525]}
  - {type: R, theta: 0, d: 0,     a: 0.088,   alpha: 1.5707963267948966,   limits: [-2.8973, 2.8973]}
tool: {xyz: [0, 0, 0.107], rpy: [0, 0, 0]}
measure: pose
