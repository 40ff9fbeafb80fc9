<!--
  KUKA LBR iiwa 14 R820 for sharc, written from the public figures collected in
  /work/shared/docs/reference.md, section 4 (no existing iiwa model file was used):
    frame offsets along the chain, all along +z in the zero configuration [m]:
      base->A1 0.1575, A1->A2 0.2025, A2->A3 0.2045, A3->A4 0.2155,
      A4->A5 0.1845, A5->A6 0.2155, A6->A7 0.081, A7->flange 0.045
    axes: A1 z, A2 y, A3 z, A4 -y, A5 z, A6 y, A7 z
    joint limits [deg]: 170 120 170 120 170 120 175
    link masses [kg]: link0 5, link1 4, link2 4, link3 3, link4 2.7, link5 1.7, link6 1.8, link7 0.3
  Assumptions (not in reference.md, chosen to be plausible):
    - each link's inertia is that of a solid cylinder spanning its segment (radius in the geom),
      centre of mass at the segment's midpoint;
    - reflected rotor inertia (armature) 0.1 ... 0.01 kg m^2, no joint friction;
    - motors are ideal torque sources: the joint position servo (computed torque) runs in C++,
      see src/sim/mujoco_plant.cpp; joint speeds are limited by the IK there.
  At the flange: a wrist F/T sensor (site "ft_sensor", force/torque sensors on it) and a 0.3 kg handle
  whose tool point (site "tool") is 0.10 m beyond the sensor. Sensor and tool sites have the flange's
  orientation, so the sensor frame and the tool frame differ only by the 0.10 m offset along z.
  Collisions are off (contact flag disabled, contype/conaffinity 0): the table and floor are for looks.
-->
<mujoco model="iiwa14_sharc">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <geom contype="0" conaffinity="0" group="1"/>
    <joint limited="true" damping="0"/>
    <default class="link">
      <geom type="capsule" rgba="0.93 0.45 0.1 1"/>
    </default>
    <default class="joint_housing">
      <geom type="cylinder" rgba="0.55 0.55 0.58 1"/>
    </default>
  </default>

  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.27 0.3" rgb2="0.3 0.32 0.35"
             width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="table" rgba="0.6 0.5 0.38 1"/>
  </asset>

  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1"/>
    <!-- Looks only: the robot stands on a table whose top is the base plane z = 0. -->
    <geom name="floor" type="plane" pos="0 0 -0.75" size="3 3 0.1" material="floor"/>
    <geom name="table_top" type="box" pos="0.35 0 -0.025" size="0.6 0.6 0.025" material="table"/>
    <geom name="table_leg" type="box" pos="0.35 0 -0.4" size="0.05 0.05 0.35" material="table"/>

    <!-- link0: the fixed base (5 kg; fixed, so its inertia never enters the dynamics). -->
    <body name="link0" pos="0 0 0">
      <inertial pos="0 0 0.07875" mass="5" diaginertia="0.02 0.02 0.02"/>
      <geom class="joint_housing" name="link0_geom" size="0.09 0.07875" pos="0 0 0.07875"/>

      <body name="link1" pos="0 0 0.1575">
        <joint name="A1" axis="0 0 1" range="-170 170" armature="0.1"/>
        <inertial pos="0 0 0.10125" mass="4" diaginertia="0.01857 0.01857 0.0098"/>
        <geom class="link" name="link1_geom" size="0.07" fromto="0 0 0.02 0 0 0.2025"/>

        <body name="link2" pos="0 0 0.2025">
          <joint name="A2" axis="0 1 0" range="-120 120" armature="0.1"/>
          <inertial pos="0 0 0.10225" mass="4" diaginertia="0.01884 0.01884 0.0098"/>
          <geom class="joint_housing" name="A2_housing" size="0.07 0.075" quat="0.7071068 0.7071068 0 0"/>
          <geom class="link" name="link2_geom" size="0.065" fromto="0 0 0.02 0 0 0.2045"/>

          <body name="link3" pos="0 0 0.2045">
            <joint name="A3" axis="0 0 1" range="-170 170" armature="0.05"/>
            <inertial pos="0 0 0.10775" mass="3" diaginertia="0.01478 0.01478 0.006338"/>
            <geom class="link" name="link3_geom" size="0.065" fromto="0 0 0.02 0 0 0.2155"/>

            <body name="link4" pos="0 0 0.2155">
              <joint name="A4" axis="0 -1 0" range="-120 120" armature="0.05"/>
              <inertial pos="0 0 0.09225" mass="2.7" diaginertia="0.01009 0.01009 0.00486"/>
              <geom class="joint_housing" name="A4_housing" size="0.065 0.07" quat="0.7071068 0.7071068 0 0"/>
              <geom class="link" name="link4_geom" size="0.06" fromto="0 0 0.02 0 0 0.1845"/>

              <body name="link5" pos="0 0 0.1845">
                <joint name="A5" axis="0 0 1" range="-170 170" armature="0.02"/>
                <inertial pos="0 0 0.10775" mass="1.7" diaginertia="0.007865 0.007865 0.002571"/>
                <geom class="link" name="link5_geom" size="0.055" fromto="0 0 0.02 0 0 0.2155"/>

                <body name="link6" pos="0 0 0.2155">
                  <joint name="A6" axis="0 1 0" range="-120 120" armature="0.02"/>
                  <inertial pos="0 0 0.0405" mass="1.8" diaginertia="0.002345 0.002345 0.002723"/>
                  <geom class="joint_housing" name="A6_housing" size="0.055 0.06" quat="0.7071068 0.7071068 0 0"/>
                  <geom class="link" name="link6_geom" size="0.05" fromto="0 0 0.02 0 0 0.081"/>

                  <body name="link7" pos="0 0 0.081">
                    <joint name="A7" axis="0 0 1" range="-175 175" armature="0.01"/>
                    <inertial pos="0 0 0.0225" mass="0.3" diaginertia="0.0002025 0.0002025 0.0003037"/>
                    <geom class="joint_housing" name="link7_geom" size="0.045 0.0225" pos="0 0 0.0225"/>
                    <site name="flange" pos="0 0 0.045" size="0.005" rgba="0.2 0.2 0.2 1"/>

                    <!-- Everything below the wrist sensor: the sensor measures this body's load. -->
                    <body name="handle" pos="0 0 0.045">
                      <inertial pos="0 0 0.05" mass="0.3" diaginertia="0.00028 0.00028 0.00006"/>
                      <geom name="ft_sensor_geom" type="cylinder" size="0.0225 0.0075" pos="0 0 0.0075"
                            rgba="0.75 0.75 0.78 1"/>
                      <geom name="handle_geom" type="capsule" size="0.018" fromto="0 0 0.02 0 0 0.09"
                            rgba="0.1 0.1 0.1 1"/>
                      <site name="ft_sensor" pos="0 0 0" size="0.006" rgba="0 0.6 1 1"/>
                      <site name="tool" pos="0 0 0.10" size="0.008" rgba="1 0 0 1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Ideal torque motors; the servo law is computed in C++. -->
  <actuator>
    <motor name="A1_motor" joint="A1" gear="1"/>
    <motor name="A2_motor" joint="A2" gear="1"/>
    <motor name="A3_motor" joint="A3" gear="1"/>
    <motor name="A4_motor" joint="A4" gear="1"/>
    <motor name="A5_motor" joint="A5" gear="1"/>
    <motor name="A6_motor" joint="A6" gear="1"/>
    <motor name="A7_motor" joint="A7" gear="1"/>
  </actuator>

  <!-- Wrist sensor: MuJoCo reports the force/torque the parent (flange) exerts on the handle, in the
       site frame, torque about the site. -->
  <sensor>
    <force name="ft_force" site="ft_sensor"/>
    <torque name="ft_torque" site="ft_sensor"/>
  </sensor>
</mujoco>
