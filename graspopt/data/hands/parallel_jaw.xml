<!--
  graspopt's parallel-jaw gripper, written from the published dimensions of the Franka
  Emika Hand (the Panda's gripper). Hand frame: the flange at the origin, the fingers
  along +z (the approach direction), the jaws sliding along y.

  Sources (approximate where marked; see docs/guide/hand.md):
  - finger joints 0.0584 m from the flange, each 0 .. 0.04 m (80 mm stroke in all):
    franka_description's hand URDF (panda_finger_joint1/2: origin z 0.0584, limit
    lower 0.0 upper 0.04);
  - the tool centre point 0.1034 m from the flange (franka_description's panda_hand_tcp):
    the fingertip centres sit there;
  - grasping force 70 N continuous (Franka Emika, Panda datasheet): each jaw's motor is
    limited to 70 N (forcerange);
  - fingertip: a sphere of 8 mm radius standing for the finger pad (graspopt's choice: the
    pad is a flat rubber insert about 18 mm wide, not a sphere);
  - the pad's contact: a soft finger (condim="4", torsional friction about the contact
    normal), as a flat rubber pad holds: graspopt reads condim 4 as the soft finger
    |m_n| <= mu rho f_n with rho = friction[1] / friction[0] (graspopt/hand/mjcf.py; MuJoCo's
    condim 4 elliptic cone bounds m_n by friction[1] f_n). rho = 4.5 mm (graspopt's
    choice): the torsion a uniformly pressed strip of the pad's 18 mm width holds, L / 4
    (the mean distance of a strip's points from its middle), the patch a flat pad makes
    on a cylinder or an edge; a full 18 mm disc would hold 6 mm (two thirds of its
    radius), so 4.5 mm is the smaller of the two. friction = "0.5 0.00225 0.0001":
    mu 0.5, 0.5 x 4.5 mm.

  q_i is the half-gap: fingertip sphere i's inner surface is q_i from the centre plane
  y = 0, so the jaws touch at q = (0, 0).
-->
<mujoco model="parallel_jaw">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom condim="3" friction="0.5 0.005 0.0001"/>
    <joint damping="1" armature="0.01"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom name="palm" type="box" size="0.02 0.1 0.025" pos="0 0 0.025" rgba="0.9 0.9 0.9 1"/>
      <body name="left_finger" pos="0 0 0.0584">
        <joint name="left" type="slide" axis="0 1 0" range="0 0.04"/>
        <geom name="left_link" type="box" size="0.01 0.004 0.02" pos="0 0.012 0.025" mass="0.015"/>
        <geom name="left_tip" type="sphere" size="0.008" pos="0 0.008 0.045" mass="0.005" condim="4" friction="0.5 0.00225 0.0001" rgba="0.9 0.5 0.1 1"/>
      </body>
      <body name="right_finger" pos="0 0 0.0584">
        <joint name="right" type="slide" axis="0 -1 0" range="0 0.04"/>
        <geom name="right_link" type="box" size="0.01 0.004 0.02" pos="0 -0.012 0.025" mass="0.015"/>
        <geom name="right_tip" type="sphere" size="0.008" pos="0 -0.008 0.045" mass="0.005" condim="4" friction="0.5 0.00225 0.0001" rgba="0.9 0.5 0.1 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="left" joint="left" gear="1" ctrlrange="-70 70" forcerange="-70 70"/>
    <motor name="right" joint="right" gear="1" ctrlrange="-70 70" forcerange="-70 70"/>
  </actuator>
</mujoco>
