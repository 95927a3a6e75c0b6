# The Franka Panda of panda.urdf, to its flange (the fixed panda_joint8): same arm as panda_mdh.yaml.
name: panda
units: {length: m, angle: rad}
urdf: {file: panda.urdf, base_link: panda_link0, tip_link: panda_link8}
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
measure: pose
