<mujoco>
  <!-- Shared defaults. Geoms are visual only: every force between parts comes from joints,
       tendons and equality constraints (contacts are disabled, so no contact softness enters). -->
  <default>
    <geom contype="0" conaffinity="0" density="0" group="1"/>
    <site group="3" size="0.002"/>
    <joint armature="0" damping="0"/>
    <equality solref="0.001 1" solimp="0.9999 0.9999 0.0001 0.5 2"/>
    <default class="arm">
      <geom material="plastic" type="capsule" size="0.004"/>
      <!-- Compliant bend/twist joints of a flexible-ish plastic arm; stiffness and damping
           are set by rig.build from models/calibration.json (N m/rad, N m s/rad). -->
      <joint type="hinge" stiffness="1" damping="0.001"/>
    </default>
    <default class="pivot">
      <joint type="hinge" damping="0.0005"/>
    </default>
    <default class="anchor">
      <site material="anchor" group="4"/>
    </default>
    <default class="tire_spring">
      <tendon width="0.0005" rgba="0.2 0.2 0.2 0"/>
    </default>
  </default>
</mujoco>
