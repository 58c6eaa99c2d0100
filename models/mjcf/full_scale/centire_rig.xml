<!-- The full-scale CenTiRe quarter-car rig of seed §4.1 (Figs 14-17), with the rigid-ring quarter
     car of §5.2 in it. This file holds the parts that are not repeated and every dimension, as
     custom numerics; rig.fullscale.centire adds the four support beams (segmented flexible
     members), the bearing blocks on their rails, the quarter car and, for the redesign, the
     stiffening struts. Units: m, kg, N. Inches converted exactly (1 in = 0.0254 m).

     Chosen where the seed is silent (the frame modes are what must match §4.1; the study,
     experiments/seed/full_scale_rig.py, reports them and tests/test_centire_rig.py holds them):
     * beam section: 5 x 5 in square tube with the seed's 3/8 in wall (HSS 5x5x3/8), the lighter
       of the two standard sizes with that wall whose sway with the loaded cage lands in the
       seed's 10-15 Hz (a 4 in tube sways below 10 Hz, a 6 in one still inside the band). The
       section is idealised with sharp corners and the nominal wall; a real tube's rounded
       corners make it lighter and less stiff in about the same proportion;
     * the beams stand on the corners of a 1.0 m square (the cage fits between them), clamped to
       the floor (the welded baseplate and its four 5/8 in bolts taken as rigid);
     * the beams in the time-domain model: six segments of 20 in (the bearing and strut heights
       fall on segment midpoints), the top half-segment rigid with the one below (a hinge there
       would need a step under 0.25 ms); the frame's modes are computed with 24 segments and
       every hinge (`modal_segments`, converged to a few tenths of a %), where the six-segment
       model's braced modes come out a few % stiff;
     * the cage rides on two bearing blocks per rail, at 1.524 m and 2.54 m (5 ft and 100 in),
       each 2e8 N/m across the rail (a size-25 profile rail block is of that order) and free
       along it (frictionless: the study is about the structure);
     * the strut's top mount sits 0.10 m behind the cage's centre of mass (the weights on the
       platform are not centred over it): the asymmetry through which the frame's pitching sway
       reaches the vertical wheel force (the study also reports 0 to 0.4 m);
     * redesign: horizontal steel struts from each beam to the walls at the upper bearing's
       height and at the top, in both directions (Fig 17's members to the adjacent walls), 1.2 m
       long, of 1.25 in Schedule 40 pipe (OD 1.660 in, wall 0.140 in): the size that puts the
       first frame mode just above 70 Hz (§4.1.2; 1 in pipe leaves it at about 70). The walls are
       taken as rigid and the struts as axial springs (their own bending is not modelled);
     * frame damping: stiffness-proportional, 1 % of critical in the frame's first mode (bolted
       steel), so higher modes are damped more;
     * the tire on the road plate holds the wheel sideways: longitudinal and lateral contact
       stiffness 2.5e5 and 1.5e5 N/m (chosen, of the order of a passenger tire's; the seed's
       vertical-only rigid ring has none), as long horizontal tendons to the road. -->
<mujoco model="centire_rig">
  <compiler angle="radian"/>
  <!-- RK4 at 0.4 ms: the stiffest freedoms (the beams' segment chains and the bearing blocks,
       near 900 Hz) stay inside RK4's stability region with their stiffness-proportional damping
       (a divergence stops the test with a message); no numerical damping on the 1 %-damped tire
       (as rigid_ring_quarter_car.xml). -->
  <option timestep="0.0004" integrator="RK4" gravity="0 0 -9.81"/>
  <custom>
    <numeric name="beam_height_m" data="3.048"/>
    <numeric name="beam_spacing_m" data="1.0"/>
    <numeric name="beam_outer_m" data="0.127"/>
    <numeric name="beam_wall_m" data="0.009525"/>
    <numeric name="beam_segments" data="6"/>
    <numeric name="steel_modulus_pa" data="200e9"/>
    <numeric name="steel_density_kg_per_m3" data="7850"/>
    <numeric name="bearing_heights_m" data="1.524 2.54"/>
    <numeric name="bearing_stiffness_n_per_m" data="2e8"/>
    <numeric name="frame_damping_ratio" data="0.01"/>
    <numeric name="modal_segments" data="24"/>
    <numeric name="tire_horizontal_n_per_m" data="2.5e5 1.5e5"/>
    <numeric name="strut_mount_offset_m" data="-0.10 0 0"/>
    <numeric name="brace_heights_m" data="2.54 3.048"/>
    <numeric name="brace_length_m" data="1.2"/>
    <numeric name="brace_outer_m" data="0.042164"/>
    <numeric name="brace_wall_m" data="0.003556"/>
    <numeric name="cage_centre_m" data="0 0 2.032"/>
    <numeric name="road_height_m" data="0.60"/>
  </custom>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.01" rgba="0.5 0.5 0.5 1"/>
    <!-- Actuator table (Fig 18): square steel tube round a concrete core; the hydraulic actuator's
         rod drives the unsprung mass (motor "hub_force", reacting on the table). The road plate
         on top is fixed. -->
    <geom name="actuator_table" type="box" pos="0 0 0.25" size="0.3 0.3 0.25" rgba="0.45 0.45 0.5 1" contype="0" conaffinity="0"/>
    <geom name="road_plate" type="box" pos="0 0 0.59" size="0.3 0.3 0.01" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>
    <!-- The inner cage: 80/20 6105-T5 extrusions (1515, 1530) and the weights on its platform,
         300 kg together (the quarter car's sprung mass), a 0.9 x 0.9 x 1.016 m box. -->
    <body name="cage" pos="0 0 2.032">
      <freejoint name="cage"/>
      <inertial pos="0 0 0" mass="300" diaginertia="46.1 46.1 40.5"/>
      <geom type="box" size="0.45 0.45 0.508" rgba="0.8 0.8 0.85 0.3" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
