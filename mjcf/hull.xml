<!--
  A low-cost torpedo AUV of the LAUV / Iver class: 1.8 m long, 0.18 m across, 45.0 kg dry, displacing
  45.4 kg of sea water (capsule volume 0.0443 m^3 at 1025 kg/m^3): 0.39 kg (3.8 N) positively buoyant,
  like the paper's vehicles, so a dead vehicle surfaces.

  MuJoCo's fluid model gives drag but no buoyancy. Buoyancy is body gravcomp on `hull` (an upward force
  at the hull's centre, the centre of buoyancy); the ballast body `keel` has no gravcomp and sits 8.5 cm
  below, so the centre of mass is 1.5 cm under the centre of buoyancy: roll and pitch right themselves.
  gravcomp = buoyant mass / hull mass = 45.39 / 37.0.

  Hydrodynamics: MuJoCo's ellipsoid fluid model with fluidcoef = (blunt 0.25, slender 0, angular 0.3,
  Kutta 1, Magnus 1). The defaults (0.5, 0.25, 1.5, ...) give 72 N of surge drag at 1 m/s, ten times a
  real torpedo's; these give 6.8 N (Cd 0.25 on the 0.0254 m^2 frontal area), a yaw damping of 11 N m at
  0.6 rad/s (cross-flow Cd ~1 integrated along the hull) and the Kutta lift that makes a yawed hull carve.

  Thrusters (site actuators, first-order lag tau = 0.15 s, saturated): a stern propeller for surge
  (+-25 N, a T200-class thruster), bow and stern tunnel thrusters for yaw (+-15 N each, 1.15 m apart:
  up to 17 N m), vertical thrusters fore and aft for depth and pitch (+-15 N each).
  The echo sounder is a rangefinder on the bow camera `echo_sounder`: 7 x 7 rays over a 10 degree field of
  view, of which the harness keeps the 37 inside the 10 degree cone. Names are spelled in harness/sim/names.py.
  The world builder attaches this model under a frame and gives the frame its free joint (dm_control's
  pattern for free bodies), so the hull has 6 degrees of freedom.
-->
<mujoco model="auv">
  <default>
    <default class="thruster">
      <general dyntype="filter" dynprm="0.15" gaintype="fixed" biastype="none" ctrllimited="true"/>
    </default>
  </default>

  <worldbody>
    <body name="hull" pos="0 0 0" gravcomp="1.2268">
      <geom name="hull_shell" type="capsule" size="0.09 0.81" euler="0 90 0" mass="37.0"
            fluidshape="ellipsoid" fluidcoef="0.25 0 0.3 1 1" rgba="0.95 0.55 0.1 1" contype="1" conaffinity="0" condim="3"/>
      <body name="keel" pos="0 0 -0.085">
        <geom name="keel_ballast" type="box" size="0.3 0.03 0.005" mass="8.0" contype="0" conaffinity="0"
              rgba="0.2 0.2 0.2 1" fluidshape="none"/>
      </body>
      <site name="nav" pos="0 0 0" size="0.02"/>
      <site name="thruster_main" pos="-0.9 0 0" size="0.03" rgba="0.2 0.2 0.9 1"/>
      <site name="thruster_bow_lateral" pos="0.55 0 0" size="0.03" rgba="0.9 0.2 0.2 1"/>
      <site name="thruster_stern_lateral" pos="-0.6 0 0" size="0.03" rgba="0.2 0.9 0.2 1"/>
      <site name="thruster_fore_vertical" pos="0.5 0 0" size="0.03" rgba="0.6 0.6 0.6 1"/>
      <site name="thruster_aft_vertical" pos="-0.5 0 0" size="0.03" rgba="0.6 0.6 0.6 1"/>
      <!-- A camera looks along its -z: xyaxes puts -z on the hull's +x (the bow). -->
      <camera name="echo_sounder" pos="0.91 0 0" xyaxes="0 -1 0 0 0 1" fovy="10" resolution="7 7"/>
    </body>
  </worldbody>

  <actuator>
    <general name="thrust_main" class="thruster" site="thruster_main" gear="1 0 0 0 0 0" ctrlrange="-25 25"/>
    <general name="thrust_bow_lateral" class="thruster" site="thruster_bow_lateral" gear="0 1 0 0 0 0"
             ctrlrange="-15 15"/>
    <general name="thrust_stern_lateral" class="thruster" site="thruster_stern_lateral" gear="0 1 0 0 0 0"
             ctrlrange="-15 15"/>
    <general name="thrust_fore_vertical" class="thruster" site="thruster_fore_vertical" gear="0 0 1 0 0 0"
             ctrlrange="-15 15"/>
    <general name="thrust_aft_vertical" class="thruster" site="thruster_aft_vertical" gear="0 0 1 0 0 0"
             ctrlrange="-15 15"/>
  </actuator>

  <sensor>
    <rangefinder name="echo_range" camera="echo_sounder" cutoff="50"/>
    <gyro name="nav_gyro" site="nav"/>
    <velocimeter name="nav_velocimeter" site="nav"/>
    <framepos name="nav_position" objtype="site" objname="nav"/>
    <framequat name="nav_orientation" objtype="site" objname="nav"/>
  </sensor>
</mujoco>
