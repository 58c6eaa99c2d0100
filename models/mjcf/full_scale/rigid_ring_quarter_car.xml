<!-- The full-scale quarter car with the CenTiRe rigid-ring tire of seed §5.2 (Figs 44-45), vertical
     only and non-rolling, as the seed simplified it: sprung mass, unsprung mass (rim, knuckle,
     brake) and the tire's belt (the rigid ring), each on a vertical slide. Table 2 gives the
     masses, the suspension and the sidewall damping. The sidewall (unsprung mass to belt) and the
     residual stiffness (belt to road) are nonlinear, compression-only springs: their laws are
     identified from the seed's findings (rig.fullscale.rigid_ring.identify_tire), which writes them
     into the "sidewall" and "residual" tendons as MuJoCo polynomial stiffness (a x + b x^2) acting
     in compression only (springlength "0 1e9": no force while the tendon is longer than 0).
     qpos = 0 is the unloaded geometry: every spring at its free length, the tire just touching
     the road. The force input acts at the unsprung mass (motor "hub_force").
     Geometry (m): a 205/60R15 tire, outer radius 0.313 m, rim radius 0.19 m. -->
<mujoco model="rigid_ring_quarter_car">
  <compiler angle="radian"/>
  <!-- RK4 at 0.5 ms: no numerical damping on the 1 %-damped tire mode (implicit Euler would add
       zeta ~ omega dt / 2 = 2 % at 14 Hz), and the belt mode near 70 Hz is resolved with
       omega dt = 0.22. -->
  <option timestep="0.0005" integrator="RK4" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="road" type="plane" size="1 1 0.01" rgba="0.4 0.4 0.4 1"/>
    <body name="sprung" pos="0 0 0.9">
      <joint name="zs" type="slide" axis="0 0 1"/>
      <!-- A quarter of a 1200 kg car body. -->
      <inertial pos="0 0 0" mass="300" diaginertia="30 30 30"/>
      <geom type="box" size="0.3 0.3 0.1" contype="0" conaffinity="0" rgba="0.6 0.6 0.7 1"/>
    </body>
    <body name="unsprung" pos="0 0 0.313">
      <joint name="zu" type="slide" axis="0 0 1"/>
      <!-- Rim, hub, knuckle and brake; half of it counted to the tire subsystem (seed §5.2). -->
      <inertial pos="0 0 0" mass="35" diaginertia="0.6 0.9 0.6"/>
      <geom type="cylinder" size="0.19 0.07" euler="1.5708 0 0" contype="0" conaffinity="0" rgba="0.7 0.7 0.7 1"/>
    </body>
    <body name="belt" pos="0 0 0.313">
      <joint name="zb" type="slide" axis="0 0 1"/>
      <!-- The rigid ring: belt and tread, 7.25 kg (Table 2), a thin ring of radius 0.30 m. -->
      <inertial pos="0 0 0" mass="7.25" diaginertia="0.33 0.65 0.33"/>
      <geom type="cylinder" size="0.313 0.103" euler="1.5708 0 0" contype="0" conaffinity="0" rgba="0.1 0.1 0.1 0.6"/>
    </body>
  </worldbody>
  <tendon>
    <!-- Suspension: linear spring and damper between sprung and unsprung mass (Table 2). -->
    <fixed name="suspension" stiffness="20000" damping="750" springlength="0">
      <joint joint="zs" coef="1"/><joint joint="zu" coef="-1"/>
    </fixed>
    <!-- Sidewall, unsprung mass to belt: Table 2's damping; the identified law is written on build. -->
    <fixed name="sidewall" damping="392" stiffness="0" springlength="0 1e9">
      <joint joint="zu" coef="1"/><joint joint="zb" coef="-1"/>
    </fixed>
    <!-- Residual (tread and contact) stiffness, belt to road; damping set by the identification. -->
    <fixed name="residual" damping="0" stiffness="0" springlength="0 1e9">
      <joint joint="zb" coef="1"/>
    </fixed>
  </tendon>
  <actuator>
    <motor name="hub_force" joint="zu"/>
  </actuator>
  <!-- Sensors are read at the start of each step, when the step's force is applied. -->
  <sensor>
    <actuatorfrc name="hub_force" actuator="hub_force"/>
    <jointpos name="zs" joint="zs"/>
    <jointpos name="zu" joint="zu"/>
    <jointpos name="zb" joint="zb"/>
    <tendonpos name="sidewall" tendon="sidewall"/>
    <tendonpos name="residual" tendon="residual"/>
  </sensor>
</mujoco>
