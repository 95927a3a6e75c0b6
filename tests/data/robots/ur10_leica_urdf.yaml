# The UR10 of tests/data/ur10-leica from its URDF (ur10.urdf: base_link is the D&H frame 0
# turned 180 deg about z, tool0 the D&H frame 6), for `make demo` and the tests: the
# tracker frame unknown (base: auto, registered from the data), the T-Mac tool of the
# data set's robot.yaml in tool0.
name: ur10-leica
units: {length: mm, angle: deg}
urdf: {file: ur10.urdf, base_link: base_link, tip_link: tool0}
base: auto
tool: {xyz: [-3.60254595755e-07, -2.86881634042e-10, 109.00000032], rpy: [0.0456263670108, -2.37311430051e-07, -89.954373633]}
measure: pose
