# A UR10 (Universal Robots' published standard D&H), in the frame of ur10.urdf's base_link
# (the D&H frame 0 turned 180 deg about z): the same arm as ur10_urdf.yaml.
name: ur10
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 180]}
joints:
  - {type: R, theta: 0, d: 127.3,   a: 0,      alpha: 90,  limits: [-360, 360]}
  - {type: R, theta: 0, d: 0,       a: -612,   alpha: 0,   limits: [-360, 360]}
  - {type: R, theta: 0, d: 0,       a: -572.3, alpha: 0,   limits: [-180, 180]}
  - {type: R, theta: 0, d: 163.941, a: 0,      alpha: 90,  limits: [-360, 360]}
  - {type: R, theta: 0, d: 115.7,   a: 0,      alpha: -90, limits: [-360, 360]}
  - {type: R, theta: 0, d: 92.2,    a: 0,      alpha: 0,   limits: [-360, 360]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
measure: pose
