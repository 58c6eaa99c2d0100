<mujoco model="corner">
  <!-- 1/5-scale double-wishbone corner (Traxxas X-Maxx-like), seed §4.2.1.1.
       Corner frame: X forward, Y left (outboard = +Y), Z up, metres; origin on the road surface
       under the wheel centre at the design ride height. Every body frame sits at that origin
       with identity orientation, so every position below (joint, site, COM, geom) reads directly
       as a hardpoint in the corner frame. Hardpoints and masses: models/README.md.

       Unsprung bookkeeping as in the seed (§4.2.1.1: connecting parts split half/half):
         upright 0.095 + wheel and tire 0.643 (tire file) + shock lower half 0.030
         + 1/2 (LCA 0.100 + UCA 0.050 + tie rod 0.010) = 0.848 kg
       The seed gives only the 0.848 kg total. The split is chosen: a plastic hub carrier with
       its axle and bearings is light, and most of the unsprung mass must be the wheel for the
       car's dominant peak (near 45 Hz, Figs 76 and 84) to sit just below the tire alone's
       (47.3 Hz, Fig 94; that test carries the wheel). With a 0.41 kg wheel the two cannot be
       both near 45 Hz and above a 9 Hz first vertical mode (experiments/calibration/calibrate.py).
       Sprung: chassis bracket 0.277 (incl. shock upper half) + bearing plate 0.900 (rig.xml)
         + 1/2 (0.160) = 1.257 kg.
       The massless tie-rod spring's 10 g sit as halves in the upright (0.100) and the bracket
       (0.282); the arms are bodies, so their halves are their own inertia. -->
  <include file="common/materials.xml"/>
  <include file="common/defaults.xml"/>

  <worldbody>
    <body name="chassis">
      <!-- Mount bracket carrying the arm pivots and the shock tower; bolted to the bearing plate. -->
      <inertial pos="0 -0.14 0.11" mass="0.282" diaginertia="4e-4 2e-4 4e-4"/>
      <geom name="bracket" type="box" pos="0 -0.16 0.11" size="0.045 0.008 0.075" material="aluminium"/>
      <geom name="shock_tower" type="capsule" fromto="0.020 -0.085 0.180 0.020 -0.152 0.180" size="0.005" material="aluminium"/>
      <site name="acc_sprung" pos="0 -0.16 0.11"/>
      <site name="lca_pivot_front" pos="0.032 -0.150 0.052"/>
      <site name="lca_pivot_back" pos="-0.032 -0.150 0.0384"/>
      <site name="uca_pivot_front" pos="0.026 -0.128 0.121"/>
      <site name="uca_pivot_back" pos="-0.026 -0.128 0.1099"/>
      <site name="shock_top" pos="0.020 -0.085 0.180"/>
      <site name="tierod_chassis" pos="-0.040 -0.135 0.082"/>
      <!-- The bracket (a plastic bulkhead) rocks fore-aft on the plate about a lateral axis
           level with the lower pivots: the upper pivots then move fore-aft against the lower
           ones, as the seed measured near the chassis (Fig 91: upper and lower arms out of
           phase in x), while the hub translates (Fig 92: in phase near the hub). Stiffness and
           damping from models/calibration.json (bracket_mount.pitch). -->
      <joint name="bracket_pitch" class="arm" pos="0 -0.165 0.040" axis="0 1 0"/>

      <!-- Lower A-arm. The pivot axis through the front and back pivots is pitched (anti-dive):
           the back pivot sits 13.6 mm lower (12 deg, as the upper arm's: the hub rises along a
           path tilted 12 deg forward, which couples its vertical motion to fore-aft motion and
           wheel roll on the tread, so the 10-20 Hz roll and steer modes show in the vertical
           FRF). The arm flexes about the shock mount (§5.3.1, Fig 97):
           inner segment (pivots to shock mount) and outer segment (shock mount to ball joint)
           are joined by a bend joint (about the pivot axis), an in-plane bend joint (about z:
           fore-aft compliance of the hub) and a twist joint (about the arm: through the C-hub
           pin it tilts the hub carrier). The shock mounts on the outer segment, 10 mm ahead of
           the arm's axis: its off-centre load twists the arm (§5.3.1). -->
      <body name="lca_inner">
        <joint name="lca_pivot" class="pivot" pos="0.032 -0.150 0.052" axis="0.9781 0 0.2079"/>
        <!-- 0.060 kg in all: 0.040 here and the legs' bending mass (below). -->
        <inertial pos="0.002 -0.108 0.050" mass="0.040" diaginertia="4.0e-5 1.7e-5 5.3e-5"/>
        <geom class="arm" fromto="0.032 -0.150 0.052 0.004 -0.066 0.055"/>
        <geom class="arm" fromto="-0.032 -0.150 0.046 0.004 -0.066 0.055"/>
        <site name="acc_lca_chassis_front" pos="0.026 -0.132 0.053"/>
        <site name="acc_lca_chassis_back" pos="-0.024 -0.132 0.048"/>
        <!-- The legs' first bending mode, lumped: their mid-span mass (a third of the inner
             segment's) on a rotational spring about the pivot line, relative to the arm's rigid
             motion. With the lower arm's flexing about the shock mount (the shock seal bounce)
             it gives the suspension alone its 45, 52 and 57 Hz peaks (Fig 98), and the car the
             arm bending the seed saw at 55-60 Hz (§5.3.2.2); stiffness: experiments/calibration/calibrate.py. -->
        <body name="lca_leg">
          <joint name="lca_leg_bend" class="arm" pos="0.0 -0.150 0.045" axis="0.9781 0 0.2079"/>
          <inertial pos="0.0 -0.108 0.050" mass="0.020" diaginertia="1e-7 1e-7 1e-7"/>
        </body>
        <body name="lca_outer">
          <joint name="lca_bend" class="arm" pos="0.004 -0.066 0.055" axis="0.9781 0 0.2079"/>
          <joint name="lca_bend_inplane" class="arm" pos="0.004 -0.066 0.055" axis="0 0 1"/>
          <joint name="lca_twist" class="arm" pos="0.004 -0.066 0.055" axis="-0.110 0.990 0.083"/>
          <!-- 0.040 kg of arm plus the shock's lower half (0.030 kg) at its mount. -->
          <inertial pos="0.007 -0.052 0.056" mass="0.070" diaginertia="1.6e-5 6.0e-6 1.8e-5"/>
          <geom class="arm" fromto="0.004 -0.066 0.055 0.000 -0.030 0.058"/>
          <geom class="arm" fromto="0.014 -0.062 0.056 0.000 -0.030 0.058" size="0.003"/>
          <site name="shock_bottom" pos="0.014 -0.062 0.056"/>
          <site name="acc_lca_hub_front" pos="0.008 -0.040 0.057"/>
          <site name="acc_lca_hub_back" pos="-0.008 -0.040 0.057"/>
          <site name="lbj" pos="0.000 -0.030 0.058"/>

          <body name="upright">
            <!-- Hub carrier with wheel bearings and steering arm; the wheel (tire file) spins on
                 it about Y at the hub centre. -->
            <!-- X-Maxx-style C-hub: the hub carrier hangs on a pin through the arm's end
                 (parallel to the pivot axis) and steers about a kingpin through the lower and
                 upper joints. The pin passes arm twist on to the hub (caster and wheel pitch),
                 which is how the off-centre shock's twisting load rolls the tire (§5.3.1). -->
            <joint name="lbj_pin" type="hinge" pos="0.000 -0.030 0.058" axis="0.9781 0 0.2079" damping="0.0002"/>
            <joint name="kingpin" type="hinge" pos="0.000 -0.030 0.058" axis="-0.0607 -0.1518 0.9865" damping="0.0002"/>
            <inertial pos="0 -0.024 0.088" mass="0.100" diaginertia="6.6e-5 4.8e-5 4.2e-5"/>
            <geom type="capsule" fromto="0.000 -0.030 0.058 -0.004 -0.040 0.123" size="0.008" material="aluminium"/>
            <geom type="cylinder" fromto="0 -0.030 0.0885 0 -0.010 0.0885" size="0.016" material="aluminium"/>
            <geom type="capsule" fromto="0 -0.030 0.085 -0.040 -0.030 0.085" size="0.004" material="aluminium"/>
            <site name="hub" pos="0 0 0.0885"/>
            <site name="acc_unsprung" pos="0 -0.020 0.0885"/>
            <site name="ubj_upright_xp" pos="0.016 -0.040 0.123"/>
            <site name="ubj_upright_xn" pos="-0.024 -0.040 0.123"/>
            <site name="ubj_upright_yp" pos="-0.004 -0.020 0.123"/>
            <site name="ubj_upright_yn" pos="-0.004 -0.060 0.123"/>
            <site name="ubj_upright_zp" pos="-0.004 -0.040 0.143"/>
            <site name="ubj_upright_zn" pos="-0.004 -0.040 0.103"/>
            <site name="tierod_upright" pos="-0.040 -0.030 0.085"/>
          </body>
        </body>
      </body>

      <!-- Upper A-arm, pivot axis pitched as the lower one (anti-dive). One rigid
           body: it is light (50 g) and closes the loop at the upper ball joint, so a second
           segment would be a near-massless body between two stiff elements; its in-plane bending
           compliance (plastic legs and pivot bushings) is lumped at the pivots instead. Twist
           about the arm's own axis leaves the ball joint in place (a local mode only). -->
      <body name="uca">
        <joint name="uca_pivot" class="pivot" pos="0.026 -0.128 0.121" axis="0.9781 0 0.2079"/>
        <joint name="uca_bend_inplane" class="arm" pos="0.000 -0.128 0.1185" axis="0 0 1"/>
        <!-- 0.050 kg in all: 0.035 here and the legs' bending mass (below, as the lower arm's). -->
        <inertial pos="-0.001 -0.085 0.120" mass="0.035" diaginertia="2.8e-5 0.84e-5 3.5e-5"/>
        <geom class="arm" fromto="0.026 -0.128 0.121 -0.004 -0.040 0.123" size="0.0035"/>
        <geom class="arm" fromto="-0.026 -0.128 0.116 -0.004 -0.040 0.123" size="0.0035"/>
        <site name="acc_uca_chassis" pos="0.000 -0.115 0.120"/>
        <site name="acc_uca_hub" pos="-0.003 -0.048 0.122"/>
        <site name="ubj" pos="-0.004 -0.040 0.123"/>
        <body name="uca_leg">
          <joint name="uca_leg_bend" class="arm" pos="0.0 -0.128 0.1155" axis="0.9781 0 0.2079"/>
          <inertial pos="0.0 -0.085 0.120" mass="0.015" diaginertia="1e-7 1e-7 1e-7"/>
        </body>
      </body>

    </body>
  </worldbody>

  <tendon>
    <!-- Closed loops as stiff springs, not equality constraints. MuJoCo's soft constraints act
         at acceleration level, so their stiffness in N/m scales with the effective mass they
         see, which changes when the wheel is removed: linearised subsystems then failed to add
         up in a prototype, most on the hub's rotations. A spring has one stiffness whatever it
         is attached to.
         Upper ball joint: stiff springs from the arm's ball to points 20 mm either side of it
         along X, Y and Z on the upright, in opposed pairs (1e5 N/m each, 2e5 N/m per axis: a
         plastic RC ball joint's compliance, chosen). To first order a pair measures the
         relative displacement and resists no rotation; opposed, the two halves of the static
         load they carry (one compressed, one stretched) cancel each other's geometric
         stiffness, which a single 20 mm spring under the joint's ~10 N would turn into
         +-500 N/m of spurious lateral stiffness. -->
    <spatial name="ubj_xp" stiffness="1e5" damping="1.5" springlength="0.02" width="0.001" rgba="0.3 0.3 0.3 1">
      <site site="ubj"/><site site="ubj_upright_xp"/>
    </spatial>
    <spatial name="ubj_xn" stiffness="1e5" damping="1.5" springlength="0.02" width="0.001" rgba="0.3 0.3 0.3 1">
      <site site="ubj"/><site site="ubj_upright_xn"/>
    </spatial>
    <spatial name="ubj_yp" stiffness="1e5" damping="1.5" springlength="0.02" width="0.001" rgba="0.3 0.3 0.3 1">
      <site site="ubj"/><site site="ubj_upright_yp"/>
    </spatial>
    <spatial name="ubj_yn" stiffness="1e5" damping="1.5" springlength="0.02" width="0.001" rgba="0.3 0.3 0.3 1">
      <site site="ubj"/><site site="ubj_upright_yn"/>
    </spatial>
    <spatial name="ubj_zp" stiffness="1e5" damping="1.5" springlength="0.02" width="0.001" rgba="0.3 0.3 0.3 1">
      <site site="ubj"/><site site="ubj_upright_zp"/>
    </spatial>
    <spatial name="ubj_zn" stiffness="1e5" damping="1.5" springlength="0.02" width="0.001" rgba="0.3 0.3 0.3 1">
      <site site="ubj"/><site site="ubj_upright_zn"/>
    </spatial>
    <!-- Tie rod (toe link): a two-force member with ball ends, so an axial spring between its
         chassis and steering-arm points. Its stiffness is the steering compliance (the toe link
         runs to the servo saver's spring; the 3 mm, 105 mm plastic rod alone would be E A / L =
         1.7e5 N/m), fitted: rig.build sets it from models/calibration.json
         (corner.tierod_stiffness_n_per_m). Its 10 g are split between chassis and upright as in
         the seed's bookkeeping. -->
    <spatial name="tierod" damping="2" springlength="0.10504" width="0.002" rgba="0.55 0.56 0.6 1">
      <site site="tierod_chassis"/><site site="tierod_upright"/>
    </spatial>
    <!-- Coil-over: spring (stock 1199 N/m coil rate, §4.2.1.1) and damper between the lower
         arm's off-centre mount and the shock tower. rig.build sets rate, free length (so the
         static pose is the design pose) and damping ("normal" or "emptied"). -->
    <spatial name="coilover" stiffness="1199" damping="0.5" springlength="0.14" width="0.004" rgba="0.8 0.1 0.1 1">
      <site site="shock_bottom"/>
      <site site="shock_top"/>
    </spatial>
  </tendon>

  <sensor>
    <!-- Virtual hub sensors (the real rig had none): translations and rotations. -->
    <framepos name="pos:hub" objtype="site" objname="hub"/>
    <framequat name="quat:hub" objtype="site" objname="hub"/>
    <!-- The accelerometer points (seed: PCB U352C67 on the sprung and unsprung masses and the
         arms) as position sensors, labels "<point>:<axis>": their accelerations are the second
         derivatives (a = -omega^2 x on a line), so the twin carries no acceleration sensors,
         which would cost about a tenth of every step (the acceleration stage of mj_forward). -->
    <framepos name="pos:sprung" objtype="site" objname="acc_sprung"/>
    <framepos name="pos:unsprung" objtype="site" objname="acc_unsprung"/>
    <framepos name="pos:lca_chassis_front" objtype="site" objname="acc_lca_chassis_front"/>
    <framepos name="pos:lca_chassis_back" objtype="site" objname="acc_lca_chassis_back"/>
    <framepos name="pos:lca_hub_front" objtype="site" objname="acc_lca_hub_front"/>
    <framepos name="pos:lca_hub_back" objtype="site" objname="acc_lca_hub_back"/>
    <framepos name="pos:uca_chassis" objtype="site" objname="acc_uca_chassis"/>
    <framepos name="pos:uca_hub" objtype="site" objname="acc_uca_hub"/>
    <tendonpos name="len:coilover" tendon="coilover"/>
  </sensor>

  <actuator>
    <!-- Ideal virtual force and moment actuators at the hub centre. rig.build points their
         refsite at the rig's corner_frame site, so the directions stay fixed in the corner
         frame (X, Y, Z) however the hub moves. -->
    <motor name="f:hub:x" site="hub" gear="1 0 0 0 0 0"/>
    <motor name="f:hub:y" site="hub" gear="0 1 0 0 0 0"/>
    <motor name="f:hub:z" site="hub" gear="0 0 1 0 0 0"/>
    <motor name="f:hub:rx" site="hub" gear="0 0 0 1 0 0"/>
    <motor name="f:hub:ry" site="hub" gear="0 0 0 0 1 0"/>
    <motor name="f:hub:rz" site="hub" gear="0 0 0 0 0 1"/>
    <!-- An ideal vertical force on the sprung mass at its accelerometer (the real rig had
         none): the internal DOF an inverse coupling of the suspension needs measured on the
         car (suspension_known's error-amplification comparison). -->
    <motor name="f:sprung:z" site="acc_sprung" gear="0 0 1 0 0 0"/>
  </actuator>
</mujoco>
