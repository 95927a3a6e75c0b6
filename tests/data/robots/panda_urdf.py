#!/usr/bin/python3
# Writes panda.urdf (run from this folder): the arm of the Craig table below, each joint frame
# turned about the joint so that the axes point every way (the same kinematics).
# Writes the test URDFs of tests/data/robots from published parameters (see each file's comment).
import numpy as np, math
def Rx(a): c,s=math.cos(a),math.sin(a); return np.array([[1,0,0],[0,c,-s],[0,s,c]])
def Ry(a): c,s=math.cos(a),math.sin(a); return np.array([[c,0,s],[0,1,0],[-s,0,c]])
def Rz(a): c,s=math.cos(a),math.sin(a); return np.array([[c,-s,0],[s,c,0],[0,0,1]])
def rpy(R):
    p=math.atan2(-R[2,0],math.hypot(R[0,0],R[1,0]))
    return (math.atan2(R[2,1],R[2,2]),p,math.atan2(R[1,0],R[0,0]))
def f(v):
    v=0.0 if abs(v)<1e-15 else float(v)
    if abs(round(v,12)-v)<1e-15: v=round(v,12)
    if v==0.0: return '0'
    r=repr(v)
    return r[:-2] if r.endswith('.0') else r
def vec(v): return ' '.join(f(x) for x in v)
pi=math.pi
# Panda, Craig (modified D&H) table of Franka's documentation: row i (a_{i-1}, d_i, alpha_{i-1}).
rows=[(0,0.333,0),(0,0,-pi/2),(0,0.316,pi/2),(0.0825,0,pi/2),(-0.0825,0.384,-pi/2),(0,0,pi/2),(0.088,0,pi/2)]
lim=[(-2.8973,2.8973),(-1.7628,1.7628),(-2.8973,2.8973),(-3.0718,-0.0698),(-2.8973,2.8973),(-0.0175,3.7525),(-2.8973,2.8973)]
# Each joint frame J_i (z on the axis) is written as child frame K_i = J_i Y_i^T, Y_i a rotation:
# origin_i = K_{i-1}^-1 J_i Y_i^T... with axis_i = Y_i e_z, so the joints point along every direction.
Ys=[np.eye(3), Rx(-pi/2), Ry(pi/2), Rx(pi/2), Rx(pi), None, np.eye(3)]
# joint 6: an oblique axis
a6=np.array([0.48,0.6,0.64]); a6/=np.linalg.norm(a6)
# Y6 with Y6 e_z = a6: Rz(phi) Ry(th)
phi=math.atan2(a6[1],a6[0]); th=math.atan2(math.hypot(a6[0],a6[1]),a6[2])
Ys[5]=Rz(phi)@Ry(th)
Yprev=np.eye(3)
out=[]
for i,(a,d,al) in enumerate(rows):
    # J_i = J_{i-1} Rz(q) Rx(al) Tx(a) Tz(d); K_{i-1} = J_{i-1} Yprev^T.
    # origin: K_{i-1}^-1 J_i K_i... K_i = J_i Y_i^T: origin_i = Yprev * Rx(al) [a,0,d-trans] * Y_i^T
    R=Yprev@Rx(al)@Ys[i].T
    p=Yprev@(Rx(al)@np.array([a,0,d]))
    axis=Ys[i]@np.array([0,0,1.0])
    out.append((p,rpy(R),axis))
    Yprev=Ys[i]
flange_p=Yprev@np.array([0,0,0.107]); flange_R=Yprev  # K_7 -> flange (J_7 Tz(0.107))

links=['panda_link0']+['panda_link%d'%k for k in range(1,9)]
s='''<?xml version="1.0"?>
<!-- A Franka Emika Panda for rcal's tests, written for rcal (not copied from franka_description):
     the kinematics are the Craig (modified D&H) table of Franka's documentation
     (frankaemika.github.io/docs/control_parameters.html: a, d, alpha per joint, flange d = 0.107 m)
     and its joint limits. Each joint's child frame is turned about the joint's position so that
     the axes point along z, y, x, -y, -z, an oblique direction and z: the same arm, every axis
     direction. panda_joint8 is the fixed flange; the hand and its fingers (a mimic joint) hang
     off it (numbers by a short script). -->
<robot name="panda">
  <link name="panda_link0"/>
'''
for i,(p,r,ax) in enumerate(out):
    s+='''  <joint name="panda_joint%d" type="revolute">
    <parent link="%s"/>
    <child link="%s"/>
    <origin xyz="%s" rpy="%s"/>
    <axis xyz="%s"/>
    <limit lower="%s" upper="%s" effort="87" velocity="2.175"/>
  </joint>
  <link name="%s">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
'''%(i+1,links[i],links[i+1],vec(p),vec(r),vec(ax),f(lim[i][0]),f(lim[i][1]),links[i+1])
s+='''  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="%s" rpy="%s"/>
  </joint>
  <link name="panda_link8"/>
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.78539816339744828"/>
  </joint>
  <link name="panda_hand"/>
  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="panda_leftfinger"/>
  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>
  <link name="panda_rightfinger"/>
</robot>
'''%(vec(flange_p),vec(rpy(flange_R)))
open('panda.urdf','w').write(s)
