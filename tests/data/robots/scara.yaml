# A SCARA arm (RRPR): every axis vertical. The tool point is off joint 4's axis, so
# every measurement (G = 3, 5, 6) identifies the complete model.
name: scara
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 400, a: 350, alpha: 0, limits: [-160, 160]}
  - {type: R, theta: 0, d: 0,   a: 300, alpha: 0, limits: [-150, 150]}
  - {type: P, theta: 0, d: 0,   a: 0,   alpha: 0, limits: [-200, 0]}
  - {type: R, theta: 0, d: 0,   a: 0,   alpha: 0, limits: [-360, 360]}
tool: {xyz: [40, 10, -120], rpy: [0, 0, 0]}
measure: pose
