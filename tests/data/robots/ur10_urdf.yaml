# The UR10 of ur10.urdf (Universal Robots' published D&H in a ROS layout): the same arm as
# ur10_dh.yaml, whose base turns the D&H frame 0 onto base_link.
name: ur10
units: {length: mm, angle: deg}
urdf: {file: ur10.urdf, base_link: base_link, tip_link: tool0}
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
measure: pose
