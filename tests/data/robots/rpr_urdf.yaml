# rpr.urdf's chain: continuous, prismatic along an oblique axis, revolute about y.
name: rpr
units: {length: mm, angle: deg}
urdf: {file: rpr.urdf, base_link: base, tip_link: flange}
base: auto
tool: {xyz: [0, 0, 50], rpy: [0, 0, 0]}
measure: pose
