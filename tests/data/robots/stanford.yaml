# The Stanford arm of the reference chapter (Sec. 10, Fig. 8, Table 3): 5 revolute
# joints and a prismatic third one. Twists as in Table 3 (phi = 90, 90, 0, -90, 90);
# frame 0 sits d0 = 200 mm from the measurement frame's z axis, so the ED&H base is
# Hayati with l0 = d0 as in the table.
name: stanford
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [200, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 400, a: 0, alpha: 90,  limits: [-170, 170]}
  - {type: R, theta: 0, d: 150, a: 0, alpha: 90,  limits: [-170, 170]}
  - {type: P, theta: 0, d: 300, a: 0, alpha: 0,   limits: [0, 500]}
  - {type: R, theta: 0, d: 0,   a: 0, alpha: -90, limits: [-170, 170]}
  - {type: R, theta: 0, d: 0,   a: 0, alpha: 90,  limits: [-120, 120]}
  - {type: R, theta: 0, d: 100, a: 0, alpha: 0,   limits: [-180, 180]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
measure: pose
