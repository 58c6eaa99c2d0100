<mujoco>
  <!-- Colours of the rig's parts (visual only). -->
  <asset>
    <material name="aluminium" rgba="0.75 0.76 0.78 1"/>
    <material name="steel" rgba="0.55 0.56 0.6 1"/>
    <material name="plastic" rgba="0.12 0.12 0.14 1"/>
    <material name="foam" rgba="0.05 0.05 0.05 1"/>
    <material name="rim" rgba="0.85 0.55 0.1 1"/>
    <material name="oak" rgba="0.72 0.55 0.35 1"/>
    <material name="spring" rgba="0.8 0.1 0.1 1"/>
    <material name="wire" rgba="0.9 0.9 0.95 1"/>
    <material name="anchor" rgba="0 0 0 0"/>
  </asset>
</mujoco>
