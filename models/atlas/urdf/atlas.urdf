<?xml version="1.0"?>
<!--
  Atlas v5 humanoid for Drake: the atlas_drake project's model.

  GENERATED FILE - do not edit by hand. Regenerate it with the script
  tools/make_atlas_urdf.py from atlas_minimal_contact.urdf (the script's docstring
  gives the command line).

  Kinematic and inertial data (joints, limits, damping, link inertials, frames,
  foot contact points, actuator order) are taken from Drake's
  atlas_minimal_contact.urdf, Copyright 2012-2022 Robot Locomotion Group @ CSAIL,
  BSD-3-Clause (see ../LICENSE). All geometry (visual and body collision shapes)
  is the atlas_drake project's own.

  Floating base: the pelvis has no joint to the world (Drake makes it free).
  30 revolute joints, 31 links, total mass 175.117964 kg; no fixed joints.

  Sensor links of the reference that carry mass were lumped (exact composite:
  mass sum, combined COM, parallel-axis inertia through the fixed-joint chain)
  into the physical link they are welded to:
    utorso (84.409 kg) <-
        r_situational_awareness_camera_link (0.1 kg)
        l_situational_awareness_camera_link (0.1 kg)
      = 84.609 kg
    head (1.4199 kg) <-
        hokuyo_link (0.057664 kg)
        head_hokuyo_frame (0.01 kg)
        left_camera_frame (0.1 kg)
        right_camera_frame (0.1 kg)
        center_top_led_frame (0.1 kg)
        center_bottom_led_frame (0.1 kg)
        left_led_frame (0.1 kg)
        right_led_frame (0.1 kg)
      = 2.087564 kg
    l_hand (0.5839 kg) <-
        l_hand_force_torque (0.1 kg)
      = 0.6839 kg
    r_hand (0.5839 kg) <-
        r_hand_force_torque (0.1 kg)
      = 0.6839 kg
  Every sensor link (massive or massless) is kept as a <frame> on its link,
  except the identity spindle-calibration placeholders, which were dropped:
    pre_spindle_cal_x pre_spindle_cal_y pre_spindle_cal_z pre_spindle_cal_roll pre_spindle_cal_pitch pre_spindle_cal_yaw
    post_spindle_cal_x post_spindle_cal_y post_spindle_cal_z post_spindle_cal_roll post_spindle_cal_pitch

  Collision geometry and naming rule:
    * Sole contact points (the reference's, radius 0, on the sole plane
      z = -0.07645 of the foot frame), 8 per foot, named
      {l,r}_foot_sole_{heel,rear,front,toe}_{inner,outer}
      (x = -0.0876, -0.0008, 0.086, 0.1728; outer = away from the midline).
    * Body shapes, named <link>_collision or <link>_<part>_collision, on
      pelvis, utorso, head, {l,r}_scap, {l,r}_uarm, {l,r}_larm, {l,r}_hand,
      {l,r}_uleg (thighs), {l,r}_lleg (shins; they end 8+ cm above the ankle).
    A robot geometry whose name does not start with l_foot_sole_ / r_foot_sole_
    touching the ground is a body (fall) contact. (Drake's SceneGraph scopes the
    names by model instance, e.g. atlas::l_foot_sole_heel_outer: compare the part
    after the last '::'.)
    All links with collision geometry are in the collision filter group
    atlas_body, which ignores itself: the robot never collides with itself,
    only with the environment.
-->
<robot name="atlas" xmlns:drake="http://drake.mit.edu">

  <material name="atlas_dark_grey"><color rgba="0.2 0.21 0.23 1.0"/></material>
  <material name="atlas_black"><color rgba="0.05 0.05 0.06 1.0"/></material>
  <material name="atlas_silver"><color rgba="0.6 0.62 0.65 1.0"/></material>
  <material name="atlas_orange"><color rgba="0.91 0.44 0.03 1.0"/></material>
  <material name="atlas_lens"><color rgba="0.1 0.18 0.3 1.0"/></material>

  <link name="pelvis">
    <inertial>
      <origin xyz="0.0111 0 0.0271" rpy="0 0 0"/>
      <mass value="9.509"/>
      <inertia ixx="0.1244" ixy="0.0008" ixz="-0.0007" iyy="0.0958" iyz="-0.0005" izz="0.1167"/>
    </inertial>
    <visual name="pelvis_block">
      <origin xyz="0 0 0.0575" rpy="0 0 0"/>
      <geometry><box size="0.22 0.31 0.105"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <visual name="pelvis_front_plate">
      <origin xyz="0.116 0 0.055" rpy="0 0 0"/>
      <geometry><box size="0.012 0.18 0.07"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="pelvis_rear_plate">
      <origin xyz="-0.116 0 0.055" rpy="0 0 0"/>
      <geometry><box size="0.012 0.24 0.09"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <collision name="pelvis_collision">
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><box size="0.24 0.32 0.125"/></geometry>
    </collision>
  </link>
  <link name="ltorso">
    <inertial>
      <origin xyz="-0.0112984 -3.15366e-06 0.0746835" rpy="0 0 0"/>
      <mass value="2.270"/>
      <inertia ixx="0.0039092" ixy="-5.04491e-08" ixz="-0.000342157" iyy="0.00341694" iyz="4.87119e-07" izz="0.00174492"/>
    </inertial>
    <visual name="ltorso_waist">
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.09"/></geometry>
      <material name="atlas_silver"/>
    </visual>
  </link>
  <link name="mtorso">
    <inertial>
      <origin xyz="-0.00816266 -0.0131245 0.0305974" rpy="0 0 0"/>
      <mass value="0.799"/>
      <inertia ixx="0.000454181" ixy="-6.10764e-05" ixz="3.94009e-05" iyy="0.000483282" iyz="5.27463e-05" izz="0.000444215"/>
    </inertial>
    <visual name="mtorso_back_pitch">
      <origin xyz="0 0 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.055" length="0.16"/></geometry>
      <material name="atlas_black"/>
    </visual>
  </link>
  <link name="utorso">
    <inertial>
      <!-- composite of utorso and 2 sensor links (see header) -->
      <origin xyz="-0.06168657944190334 0.0022945632261343355 0.31680933825006796" rpy="0 0 0"/>
      <mass value="84.609"/>
      <inertia ixx="1.6238936310109326" ixy="-0.03190032417345673" ixz="0.08166179765358295" iyy="1.655377240522805" iyz="0.04721536770440497" izz="0.5773621205100403"/>
    </inertial>
    <visual name="utorso_chest">
      <origin xyz="0.035 0 0.285" rpy="0 0 0"/>
      <geometry><box size="0.27 0.33 0.43"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <visual name="utorso_belly">
      <origin xyz="0.025 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.21 0.24 0.1"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="utorso_chest_plate">
      <origin xyz="0.176 0 0.3" rpy="0 0 0"/>
      <geometry><box size="0.012 0.22 0.24"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="utorso_backpack">
      <origin xyz="-0.215 0 0.275" rpy="0 0 0"/>
      <geometry><box size="0.23 0.34 0.49"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="utorso_backpack_panel">
      <origin xyz="-0.336 0 0.28" rpy="0 0 0"/>
      <geometry><box size="0.012 0.24 0.32"/></geometry>
      <material name="atlas_orange"/>
    </visual>
    <visual name="utorso_shoulder_yoke">
      <origin xyz="0.1406 0 0.47" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.035" length="0.4512"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="utorso_neck_mount">
      <origin xyz="0.2 0 0.505" rpy="0 0 0"/>
      <geometry><box size="0.06 0.1 0.13"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="utorso_sa_post_left">
      <origin xyz="0.155 0.121 0.635" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.27"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="utorso_sa_post_right">
      <origin xyz="0.155 -0.121 0.635" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.27"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="utorso_sa_camera_left">
      <origin xyz="0.155 0.121 0.785" rpy="0 0 1.309"/>
      <geometry><box size="0.035 0.035 0.03"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="utorso_sa_camera_right">
      <origin xyz="0.155 -0.121 0.785" rpy="0 0 -1.309"/>
      <geometry><box size="0.035 0.035 0.03"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <collision name="utorso_chest_collision">
      <origin xyz="0.045 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.29 0.34 0.54"/></geometry>
    </collision>
    <collision name="utorso_backpack_collision">
      <origin xyz="-0.22 0 0.275" rpy="0 0 0"/>
      <geometry><box size="0.24 0.34 0.49"/></geometry>
    </collision>
  </link>
  <link name="head">
    <inertial>
      <!-- composite of head and 8 sensor links (see header) -->
      <origin xyz="-0.052611405881687924 3.3987221134298134e-05 0.026068863352692415" rpy="0 0 0"/>
      <mass value="2.0875640000000004"/>
      <inertia ixx="0.012099559603419479" ixy="-9.265210521353551e-07" ixz="-0.0004500744980941782" iyy="0.013340906722504757" iyz="-2.133134798411394e-06" izz="0.013374388856629598"/>
    </inertial>
    <visual name="head_body">
      <origin xyz="-0.06 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.16 0.17 0.14"/></geometry>
      <material name="atlas_orange"/>
    </visual>
    <visual name="head_face">
      <origin xyz="0.025 0 -0.0025" rpy="0 0 0"/>
      <geometry><box size="0.01 0.15 0.055"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="head_lens_left">
      <origin xyz="0.032 0.035 -0.002" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.012" length="0.01"/></geometry>
      <material name="atlas_lens"/>
    </visual>
    <visual name="head_lens_right">
      <origin xyz="0.032 -0.035 -0.002" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.012" length="0.01"/></geometry>
      <material name="atlas_lens"/>
    </visual>
    <visual name="head_hokuyo_spindle">
      <origin xyz="-0.0446 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.032" length="0.03"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="head_hokuyo">
      <origin xyz="-0.0146 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.022" length="0.035"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <collision name="head_collision">
      <origin xyz="-0.0525 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.175 0.17 0.2"/></geometry>
    </collision>
  </link>
  <link name="l_clav">
    <inertial>
      <origin xyz="0 0 -0.084" rpy="0 0 0"/>
      <mass value="4.466"/>
      <inertia ixx="0.011" ixy="0" ixz="0" iyy="0.009" iyz="0.004" izz="0.004"/>
    </inertial>
    <visual name="l_clav_shz_actuator">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="l_clav_strut">
      <origin xyz="0 -0.065 -0.12" rpy="3.141592654 -0.51238946 -1.570796327"/>
      <geometry><drake:capsule radius="0.045" length="0.183575598"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
  </link>
  <link name="l_scap">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.899"/>
      <inertia ixx="0.00319" ixy="0" ixz="0" iyy="0.00583" iyz="0" izz="0.00583"/>
    </inertial>
    <visual name="l_scap_shx_actuator">
      <origin xyz="0 0 0" rpy="0 -1.570796327 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="l_scap_strut">
      <origin xyz="0 -0.09 -0.006" rpy="3.141592654 -1.451367401 -1.570796327"/>
      <geometry><drake:capsule radius="0.05" length="0.100717426"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <collision name="l_scap_collision">
      <origin xyz="0 -0.03 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>
  <link name="l_uarm">
    <inertial>
      <origin xyz="0 0.065 0" rpy="0 0 0"/>
      <mass value="4.386"/>
      <inertia ixx="0.00656" ixy="0" ixz="0" iyy="0.00358" iyz="0" izz="0.00656"/>
    </inertial>
    <visual name="l_uarm_body">
      <origin xyz="0 -0.045 0.0035" rpy="0 -1.493174818 1.570796327"/>
      <geometry><drake:capsule radius="0.055" length="0.090271812"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <visual name="l_uarm_band">
      <origin xyz="0 -0.03 0" rpy="0 -1.570796327 -1.570796327"/>
      <geometry><cylinder radius="0.057" length="0.02"/></geometry>
      <material name="atlas_orange"/>
    </visual>
    <collision name="l_uarm_collision">
      <origin xyz="0 -0.05 0.0035" rpy="0 -1.500910325 1.570796327"/>
      <geometry><drake:capsule radius="0.055" length="0.100244701"/></geometry>
    </collision>
  </link>
  <link name="l_larm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.248"/>
      <inertia ixx="0.00265" ixy="0" ixz="0" iyy="0.00446" iyz="0" izz="0.00446"/>
    </inertial>
    <visual name="l_larm_elx_actuator">
      <origin xyz="0 0 0" rpy="0 -1.570796327 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="l_larm_forearm">
      <origin xyz="0 -0.14 -0.004" rpy="3.141592654 -1.53081764 -1.570796327"/>
      <geometry><drake:capsule radius="0.045" length="0.200159936"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <collision name="l_larm_collision">
      <origin xyz="0 -0.15 -0.0045" rpy="3.141592654 -1.536194758 -1.570796327"/>
      <geometry><drake:capsule radius="0.05" length="0.260155723"/></geometry>
    </collision>
  </link>
  <link name="l_ufarm">
    <inertial>
      <origin xyz="0.00015 0.08296 0.00037" rpy="0 0 0"/>
      <mass value="2.4798"/>
      <inertia ixx="0.012731" ixy="0" ixz="0" iyy="0.002857" iyz="0" izz="0.011948"/>
    </inertial>
    <visual name="l_ufarm_housing">
      <origin xyz="0 0.07 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.048" length="0.12"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="l_ufarm_band">
      <origin xyz="0 0.11 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.05" length="0.015"/></geometry>
      <material name="atlas_orange"/>
    </visual>
  </link>
  <link name="l_lfarm">
    <inertial>
      <origin xyz="0.00017 -0.02515 0.00163" rpy="0 0 0"/>
      <mass value="0.648"/>
      <inertia ixx="0.000764" ixy="0" ixz="0" iyy="0.000429" iyz="0" izz="0.000825"/>
    </inertial>
    <visual name="l_lfarm_mwx_actuator">
      <origin xyz="0 0 0" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.036" length="0.09"/></geometry>
      <material name="atlas_silver"/>
    </visual>
  </link>
  <link name="l_hand">
    <inertial>
      <!-- composite of l_hand and 1 sensor links (see header) -->
      <origin xyz="0.00013660476677876884 -0.08786430910951894 1.7075595847346105e-05" rpy="0 0 0"/>
      <mass value="0.6839"/>
      <inertia ixx="0.000555203783762246" ixy="-5.861710542476971e-07" ixz="-2.732095335575377e-10" iyy="0.0004870022198274601" iyz="-7.327138178096214e-08" izz="0.0005462059352873228"/>
    </inertial>
    <visual name="l_hand_wrist">
      <origin xyz="0 -0.0575 0" rpy="0 -1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.038" length="0.115"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="l_hand_force_torque_disk">
      <origin xyz="0 -0.1245 0" rpy="0 -1.570796327 -1.570796327"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="l_hand_palm">
      <origin xyz="0 -0.165 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.06 0.06"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <collision name="l_hand_collision">
      <origin xyz="0 -0.11 0" rpy="0 0 0"/>
      <geometry><box size="0.096 0.18 0.09"/></geometry>
    </collision>
  </link>
  <link name="r_clav">
    <inertial>
      <origin xyz="0 0 -0.084" rpy="0 0 0"/>
      <mass value="4.466"/>
      <inertia ixx="0.011" ixy="0" ixz="0" iyy="0.009" iyz="0.004" izz="0.004"/>
    </inertial>
    <visual name="r_clav_shz_actuator">
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="r_clav_strut">
      <origin xyz="0 -0.065 -0.12" rpy="3.141592654 0.51238946 1.570796327"/>
      <geometry><drake:capsule radius="0.045" length="0.183575598"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
  </link>
  <link name="r_scap">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.899"/>
      <inertia ixx="0.00319" ixy="0" ixz="0" iyy="0.00583" iyz="0" izz="0.00583"/>
    </inertial>
    <visual name="r_scap_shx_actuator">
      <origin xyz="0 0 0" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="r_scap_strut">
      <origin xyz="0 -0.09 -0.006" rpy="3.141592654 1.451367401 1.570796327"/>
      <geometry><drake:capsule radius="0.05" length="0.100717426"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <collision name="r_scap_collision">
      <origin xyz="0 -0.03 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>
  <link name="r_uarm">
    <inertial>
      <origin xyz="0 0.065 0" rpy="0 0 0"/>
      <mass value="4.386"/>
      <inertia ixx="0.00656" ixy="0" ixz="0" iyy="0.00358" iyz="0" izz="0.00656"/>
    </inertial>
    <visual name="r_uarm_body">
      <origin xyz="0 -0.045 0.0035" rpy="0 1.493174818 -1.570796327"/>
      <geometry><drake:capsule radius="0.055" length="0.090271812"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <visual name="r_uarm_band">
      <origin xyz="0 -0.03 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.057" length="0.02"/></geometry>
      <material name="atlas_orange"/>
    </visual>
    <collision name="r_uarm_collision">
      <origin xyz="0 -0.05 0.0035" rpy="0 1.500910325 -1.570796327"/>
      <geometry><drake:capsule radius="0.055" length="0.100244701"/></geometry>
    </collision>
  </link>
  <link name="r_larm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.248"/>
      <inertia ixx="0.00265" ixy="0" ixz="0" iyy="0.00446" iyz="0" izz="0.00446"/>
    </inertial>
    <visual name="r_larm_elx_actuator">
      <origin xyz="0 0 0" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="r_larm_forearm">
      <origin xyz="0 -0.14 -0.004" rpy="3.141592654 1.53081764 1.570796327"/>
      <geometry><drake:capsule radius="0.045" length="0.200159936"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <collision name="r_larm_collision">
      <origin xyz="0 -0.15 -0.0045" rpy="3.141592654 1.536194758 1.570796327"/>
      <geometry><drake:capsule radius="0.05" length="0.260155723"/></geometry>
    </collision>
  </link>
  <link name="r_ufarm">
    <inertial>
      <origin xyz="0.00015 0.08296 0.00037" rpy="0 0 0"/>
      <mass value="2.4798"/>
      <inertia ixx="0.012731" ixy="0" ixz="0" iyy="0.002857" iyz="0" izz="0.011948"/>
    </inertial>
    <visual name="r_ufarm_housing">
      <origin xyz="0 0.07 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.048" length="0.12"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="r_ufarm_band">
      <origin xyz="0 0.11 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.05" length="0.015"/></geometry>
      <material name="atlas_orange"/>
    </visual>
  </link>
  <link name="r_lfarm">
    <inertial>
      <origin xyz="0.00017 -0.02515 0.00163" rpy="0 0 0"/>
      <mass value="0.648"/>
      <inertia ixx="0.000764" ixy="0" ixz="0" iyy="0.000429" iyz="0" izz="0.000825"/>
    </inertial>
    <visual name="r_lfarm_mwx_actuator">
      <origin xyz="0 0 0" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.036" length="0.09"/></geometry>
      <material name="atlas_silver"/>
    </visual>
  </link>
  <link name="r_hand">
    <inertial>
      <!-- composite of r_hand and 1 sensor links (see header) -->
      <origin xyz="0.00013660476677876884 -0.08786430910951894 1.7075595847346105e-05" rpy="0 0 0"/>
      <mass value="0.6839"/>
      <inertia ixx="0.000555203783762246" ixy="-5.861710542476971e-07" ixz="-2.732095335575377e-10" iyy="0.0004870022198274601" iyz="-7.327138178096214e-08" izz="0.0005462059352873228"/>
    </inertial>
    <visual name="r_hand_wrist">
      <origin xyz="0 -0.0575 0" rpy="0 1.570796327 -1.570796327"/>
      <geometry><cylinder radius="0.038" length="0.115"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="r_hand_force_torque_disk">
      <origin xyz="0 -0.1245 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="r_hand_palm">
      <origin xyz="0 -0.165 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.06 0.06"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <collision name="r_hand_collision">
      <origin xyz="0 -0.11 0" rpy="0 0 0"/>
      <geometry><box size="0.096 0.18 0.09"/></geometry>
    </collision>
  </link>
  <link name="l_uglut">
    <inertial>
      <origin xyz="0.00529262 -0.00344732 0.00313046" rpy="0 0 0"/>
      <mass value="1.959"/>
      <inertia ixx="0.00074276" ixy="-3.79607e-08" ixz="-2.79549e-05" iyy="0.000688179" iyz="-3.2735e-08" izz="0.00041242"/>
    </inertial>
    <visual name="l_uglut_hpz_actuator">
      <origin xyz="0 0 -0.015" rpy="0 0 3.141592654"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="atlas_silver"/>
    </visual>
  </link>
  <link name="l_lglut">
    <inertial>
      <origin xyz="0.0133341 0.0170484 -0.0312052" rpy="0 0 0"/>
      <mass value="0.898"/>
      <inertia ixx="0.000691326" ixy="-2.24344e-05" ixz="2.50508e-06" iyy="0.00126856" iyz="0.000137862" izz="0.00106487"/>
    </inertial>
    <visual name="l_lglut_hpx_actuator">
      <origin xyz="0 0 -0.03" rpy="0 -1.570796327 -3.141592654"/>
      <geometry><cylinder radius="0.045" length="0.13"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="l_lglut_bracket">
      <origin xyz="0.03 0.01375 -0.048" rpy="3.141592654 -0.881269098 0.412410442"/>
      <geometry><drake:capsule radius="0.04" length="0.056588426"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
  </link>
  <link name="l_uleg">
    <inertial>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <mass value="8.204"/>
      <inertia ixx="0.09" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
    <visual name="l_uleg_hpy_actuator">
      <origin xyz="0 0 0" rpy="0 -1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="l_uleg_thigh">
      <origin xyz="-0.0225 0 -0.185" rpy="3.141592654 -0.165148677 3.141592654"/>
      <geometry><drake:capsule radius="0.072" length="0.273724314"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <visual name="l_uleg_shield">
      <origin xyz="-0.02 0.074 -0.19" rpy="0 -0.165 3.141592654"/>
      <geometry><box size="0.1 0.012 0.16"/></geometry>
      <material name="atlas_orange"/>
    </visual>
    <collision name="l_uleg_collision">
      <origin xyz="-0.0225 0 -0.18" rpy="3.141592654 -0.159351641 3.141592654"/>
      <geometry><drake:capsule radius="0.075" length="0.283593018"/></geometry>
    </collision>
  </link>
  <link name="l_lleg">
    <inertial>
      <origin xyz="0.001 0 -0.187" rpy="0 0 0"/>
      <mass value="4.515"/>
      <inertia ixx="0.077" ixy="0" ixz="-0.003" iyy="0.076" iyz="0" izz="0.01"/>
    </inertial>
    <visual name="l_lleg_kny_actuator">
      <origin xyz="0 0 0" rpy="0 -1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.058" length="0.12"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="l_lleg_shin">
      <origin xyz="0 0 -0.16" rpy="3.141592654 0 0"/>
      <geometry><drake:capsule radius="0.058" length="0.24"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <visual name="l_lleg_ankle_rod_inner">
      <origin xyz="-0.03 -0.035 -0.32" rpy="3.141592654 0 0"/>
      <geometry><cylinder radius="0.012" length="0.16"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="l_lleg_ankle_rod_outer">
      <origin xyz="-0.03 0.035 -0.32" rpy="3.141592654 0 0"/>
      <geometry><cylinder radius="0.012" length="0.16"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <collision name="l_lleg_collision">
      <origin xyz="0 0 -0.155" rpy="3.141592654 0 0"/>
      <geometry><drake:capsule radius="0.06" length="0.25"/></geometry>
    </collision>
  </link>
  <link name="l_talus">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.125"/>
      <inertia ixx="1.01674e-05" ixy="0" ixz="0" iyy="8.42775e-06" iyz="0" izz="1.30101e-05"/>
    </inertial>
    <visual name="l_talus_cross">
      <origin xyz="0 0 0" rpy="0 -1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.028" length="0.085"/></geometry>
      <material name="atlas_silver"/>
    </visual>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.027 0 -0.067" rpy="0 0 0"/>
      <mass value="2.410"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.007" iyz="0" izz="0.008"/>
    </inertial>
    <visual name="l_foot_ankle_block">
      <origin xyz="0 0 -0.025" rpy="0 0 3.141592654"/>
      <geometry><box size="0.09 0.08 0.05"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="l_foot_base">
      <origin xyz="0.0426 0.0017 -0.06645" rpy="0 0 0"/>
      <geometry><box size="0.2604 0.1286 0.02"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="l_foot_upper">
      <origin xyz="0.0351 0.0017 -0.04395" rpy="0 0 0"/>
      <geometry><box size="0.2254 0.1126 0.025"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <collision name="l_foot_sole_heel_outer">
      <origin xyz="-0.0876 0.066 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="l_foot_sole_heel_inner">
      <origin xyz="-0.0876 -0.0626 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="l_foot_sole_toe_outer">
      <origin xyz="0.1728 0.066 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="l_foot_sole_toe_inner">
      <origin xyz="0.1728 -0.0626 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="l_foot_sole_front_outer">
      <origin xyz="0.086 0.066 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="l_foot_sole_front_inner">
      <origin xyz="0.086 -0.0626 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="l_foot_sole_rear_outer">
      <origin xyz="-0.0008 0.066 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="l_foot_sole_rear_inner">
      <origin xyz="-0.0008 -0.0626 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
  </link>
  <link name="r_uglut">
    <inertial>
      <origin xyz="0.00529262 0.00344732 0.00313046" rpy="0 0 0"/>
      <mass value="1.959"/>
      <inertia ixx="0.00074276" ixy="3.79607e-08" ixz="-2.79549e-05" iyy="0.000688179" iyz="3.2735e-08" izz="0.00041242"/>
    </inertial>
    <visual name="r_uglut_hpz_actuator">
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="atlas_silver"/>
    </visual>
  </link>
  <link name="r_lglut">
    <inertial>
      <origin xyz="0.0133341 -0.0170484 -0.0312052" rpy="0 0 0"/>
      <mass value="0.898"/>
      <inertia ixx="0.000691326" ixy="2.24344e-05" ixz="2.50508e-06" iyy="0.00126856" iyz="-0.000137862" izz="0.00106487"/>
    </inertial>
    <visual name="r_lglut_hpx_actuator">
      <origin xyz="0 0 -0.03" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.045" length="0.13"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="r_lglut_bracket">
      <origin xyz="0.03 -0.01375 -0.048" rpy="3.141592654 0.881269098 2.729182212"/>
      <geometry><drake:capsule radius="0.04" length="0.056588426"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
  </link>
  <link name="r_uleg">
    <inertial>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <mass value="8.204"/>
      <inertia ixx="0.09" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
    <visual name="r_uleg_hpy_actuator">
      <origin xyz="0 0 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="r_uleg_thigh">
      <origin xyz="-0.0225 0 -0.185" rpy="3.141592654 0.165148677 0"/>
      <geometry><drake:capsule radius="0.072" length="0.273724314"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <visual name="r_uleg_shield">
      <origin xyz="-0.02 -0.074 -0.19" rpy="0 0.165 0"/>
      <geometry><box size="0.1 0.012 0.16"/></geometry>
      <material name="atlas_orange"/>
    </visual>
    <collision name="r_uleg_collision">
      <origin xyz="-0.0225 0 -0.18" rpy="3.141592654 0.159351641 0"/>
      <geometry><drake:capsule radius="0.075" length="0.283593018"/></geometry>
    </collision>
  </link>
  <link name="r_lleg">
    <inertial>
      <origin xyz="0.001 0 -0.187" rpy="0 0 0"/>
      <mass value="4.515"/>
      <inertia ixx="0.077" ixy="-0" ixz="-0.003" iyy="0.076" iyz="-0" izz="0.01"/>
    </inertial>
    <visual name="r_lleg_kny_actuator">
      <origin xyz="0 0 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.058" length="0.12"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="r_lleg_shin">
      <origin xyz="0 0 -0.16" rpy="3.141592654 0 3.141592654"/>
      <geometry><drake:capsule radius="0.058" length="0.24"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <visual name="r_lleg_ankle_rod_inner">
      <origin xyz="-0.03 0.035 -0.32" rpy="3.141592654 0 3.141592654"/>
      <geometry><cylinder radius="0.012" length="0.16"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <visual name="r_lleg_ankle_rod_outer">
      <origin xyz="-0.03 -0.035 -0.32" rpy="3.141592654 0 3.141592654"/>
      <geometry><cylinder radius="0.012" length="0.16"/></geometry>
      <material name="atlas_silver"/>
    </visual>
    <collision name="r_lleg_collision">
      <origin xyz="0 0 -0.155" rpy="3.141592654 0 3.141592654"/>
      <geometry><drake:capsule radius="0.06" length="0.25"/></geometry>
    </collision>
  </link>
  <link name="r_talus">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.125"/>
      <inertia ixx="1.01674e-05" ixy="0" ixz="0" iyy="8.42775e-06" iyz="0" izz="1.30101e-05"/>
    </inertial>
    <visual name="r_talus_cross">
      <origin xyz="0 0 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.028" length="0.085"/></geometry>
      <material name="atlas_silver"/>
    </visual>
  </link>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.027 0 -0.067" rpy="0 0 0"/>
      <mass value="2.41"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.007" iyz="0" izz="0.008"/>
    </inertial>
    <visual name="r_foot_ankle_block">
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.09 0.08 0.05"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="r_foot_base">
      <origin xyz="0.0426 -0.0017 -0.06645" rpy="0 0 0"/>
      <geometry><box size="0.2604 0.1286 0.02"/></geometry>
      <material name="atlas_black"/>
    </visual>
    <visual name="r_foot_upper">
      <origin xyz="0.0351 -0.0017 -0.04395" rpy="0 0 0"/>
      <geometry><box size="0.2254 0.1126 0.025"/></geometry>
      <material name="atlas_dark_grey"/>
    </visual>
    <collision name="r_foot_sole_heel_inner">
      <origin xyz="-0.0876 0.0626 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="r_foot_sole_heel_outer">
      <origin xyz="-0.0876 -0.066 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="r_foot_sole_toe_inner">
      <origin xyz="0.1728 0.0626 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="r_foot_sole_toe_outer">
      <origin xyz="0.1728 -0.066 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="r_foot_sole_front_inner">
      <origin xyz="0.086 0.0626 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="r_foot_sole_front_outer">
      <origin xyz="0.086 -0.066 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="r_foot_sole_rear_inner">
      <origin xyz="-0.0008 0.0626 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
    <collision name="r_foot_sole_rear_outer">
      <origin xyz="-0.0008 -0.066 -0.07645" rpy="0 0 0"/>
      <geometry><sphere radius="0.0"/></geometry>
    </collision>
  </link>

  <joint name="back_bkx" type="revolute">
    <parent link="mtorso"/>
    <child link="utorso"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.523599" effort="300" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="back_bky" type="revolute">
    <parent link="ltorso"/>
    <child link="mtorso"/>
    <origin xyz="0 0 0.162" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.219388" upper="0.538783" effort="445" velocity="9"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="back_bkz" type="revolute">
    <parent link="pelvis"/>
    <child link="ltorso"/>
    <origin xyz="-0.0125 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.663225" upper="0.663225" effort="106" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_arm_elx" type="revolute">
    <parent link="l_uarm"/>
    <child link="l_larm"/>
    <origin xyz="0 -0.119 0.0092" rpy="0 0 0"/>
    <axis xyz="-1.0 -0.0 -0.0"/>
    <limit lower="0" upper="2.35619" effort="112" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_arm_ely" type="revolute">
    <parent link="l_scap"/>
    <child link="l_uarm"/>
    <origin xyz="0 -0.187 -0.016" rpy="0 0 0"/>
    <axis xyz="-0.0 -1.0 -0.0"/>
    <limit lower="0" upper="3.14159" effort="63" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_arm_shx" type="revolute">
    <parent link="l_clav"/>
    <child link="l_scap"/>
    <origin xyz="0 -0.11 -0.245" rpy="0 0 0"/>
    <axis xyz="-1.0 -0.0 -0.0"/>
    <limit lower="-1.5708" upper="1.5708" effort="99" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_arm_shz" type="revolute">
    <parent link="utorso"/>
    <child link="l_clav"/>
    <origin xyz="0.1406 0.2256 0.4776" rpy="0 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="0.785398" effort="87" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_arm_mwx" type="revolute">
    <parent link="l_ufarm"/>
    <child link="l_lfarm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.7628" upper="1.7628" effort="25" velocity="10"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_arm_uwy" type="revolute">
    <parent link="l_larm"/>
    <child link="l_ufarm"/>
    <origin xyz="0 -0.29955 -0.00921" rpy="0 3.14159265359 0"/>
    <axis xyz="-0.0 -1.0 -0.0"/>
    <limit lower="-3.011" upper="3.011" effort="25" velocity="10"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_arm_lwy" type="revolute">
    <parent link="l_lfarm"/>
    <child link="l_hand"/>
    <origin xyz="0 0 0" rpy="0 3.14159265359 0"/>
    <axis xyz="-0.0 -1.0 -0.0"/>
    <limit lower="-2.9671" upper="2.9671" effort="25" velocity="10"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_leg_akx" type="revolute">
    <parent link="l_talus"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="360" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_leg_aky" type="revolute">
    <parent link="l_lleg"/>
    <child link="l_talus"/>
    <origin xyz="0 0 -0.422" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.7" effort="740" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_leg_hpx" type="revolute">
    <parent link="l_uglut"/>
    <child link="l_lglut"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.523599" effort="530" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_leg_hpy" type="revolute">
    <parent link="l_lglut"/>
    <child link="l_uleg"/>
    <origin xyz="0.05 0.0225 -0.066" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.61234" upper="0.65764" effort="840" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_leg_hpz" type="revolute">
    <parent link="pelvis"/>
    <child link="l_uglut"/>
    <origin xyz="0 0.089 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.174358" upper="0.786794" effort="275" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="l_leg_kny" type="revolute">
    <parent link="l_uleg"/>
    <child link="l_lleg"/>
    <origin xyz="-0.05 0 -0.374" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.35637" effort="890" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="neck_ay" type="revolute">
    <parent link="utorso"/>
    <child link="head"/>
    <origin xyz="0.2546 0 0.6215" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.602139" upper="1.14319" effort="25" velocity="6.28"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_arm_elx" type="revolute">
    <parent link="r_uarm"/>
    <child link="r_larm"/>
    <origin xyz="0 -0.119 0.0092" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.35619" upper="0" effort="112" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_arm_ely" type="revolute">
    <parent link="r_scap"/>
    <child link="r_uarm"/>
    <origin xyz="0 -0.187 -0.016" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.14159" effort="63" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_arm_shx" type="revolute">
    <parent link="r_clav"/>
    <child link="r_scap"/>
    <origin xyz="0 -0.11 -0.245" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="99" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_arm_shz" type="revolute">
    <parent link="utorso"/>
    <child link="r_clav"/>
    <origin xyz="0.1406 -0.2256 0.4776" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398" upper="1.5708" effort="87" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_arm_mwx" type="revolute">
    <parent link="r_ufarm"/>
    <child link="r_lfarm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.7628" upper="1.7628" effort="25" velocity="10"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_arm_uwy" type="revolute">
    <parent link="r_larm"/>
    <child link="r_ufarm"/>
    <origin xyz="0 -0.29955 -0.00921" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.011" upper="3.011" effort="25" velocity="10"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_arm_lwy" type="revolute">
    <parent link="r_lfarm"/>
    <child link="r_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9671" upper="2.9671" effort="25" velocity="10"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_leg_akx" type="revolute">
    <parent link="r_talus"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="360" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_leg_aky" type="revolute">
    <parent link="r_lleg"/>
    <child link="r_talus"/>
    <origin xyz="0 0 -0.422" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.7" effort="740" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_leg_hpx" type="revolute">
    <parent link="r_uglut"/>
    <child link="r_lglut"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.523599" effort="530" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_leg_hpy" type="revolute">
    <parent link="r_lglut"/>
    <child link="r_uleg"/>
    <origin xyz="0.05 -0.0225 -0.066" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.61234" upper="0.65764" effort="840" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_leg_hpz" type="revolute">
    <parent link="pelvis"/>
    <child link="r_uglut"/>
    <origin xyz="0 -0.089 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.786794" upper="0.174358" effort="275" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <joint name="r_leg_kny" type="revolute">
    <parent link="r_uleg"/>
    <child link="r_lleg"/>
    <origin xyz="-0.05 0 -0.374" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.35637" effort="890" velocity="12"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <!-- Named frames: sensor links of the reference and its own frames. -->
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="r_situational_awareness_camera_link" link="utorso" xyz="0.155 -0.121 0.785" rpy="0 0 -1.309"/>
  <!-- massless link -->
  <frame name="r_situational_awareness_camera_optical_frame" link="utorso" xyz="0.155 -0.121 0.785" rpy="-1.5708 0 -2.8798"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="l_situational_awareness_camera_link" link="utorso" xyz="0.155 0.121 0.785" rpy="0 0 1.309"/>
  <!-- massless link -->
  <frame name="l_situational_awareness_camera_optical_frame" link="utorso" xyz="0.155 0.121 0.785" rpy="-1.5708 0 -0.26180000000000003"/>
  <!-- massless link -->
  <frame name="pre_spindle" link="head" xyz="-0.0446 0 0.0880" rpy="0 0 0"/>
  <!-- massless link -->
  <frame name="post_spindle" link="head" xyz="-0.0446 0 0.0880" rpy="0 0 0"/>
  <!-- lumped sensor link, 0.057664 kg -->
  <frame name="hokuyo_link" link="head" xyz="-0.0446 0 0.0880" rpy="0 0 0"/>
  <!-- lumped sensor link, 0.01 kg -->
  <frame name="head_hokuyo_frame" link="head" xyz="-0.014600000000000002 0 0.103" rpy="0 0 0"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="left_camera_frame" link="head" xyz="0.0 0.035 -0.002" rpy="0 0 0"/>
  <!-- massless link -->
  <frame name="left_camera_optical_frame" link="head" xyz="0 0.035 -0.002" rpy="-1.5708 0 -1.5708"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="right_camera_frame" link="head" xyz="0.0 -0.035 -0.002" rpy="0 0 0"/>
  <!-- massless link -->
  <frame name="right_camera_optical_frame" link="head" xyz="0 -0.035 -0.002" rpy="-1.5708 0 -1.5708"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="center_top_led_frame" link="head" xyz="0.01125 0.0 0.0105" rpy="0 0 0"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="center_bottom_led_frame" link="head" xyz="0.01125 0.0 -0.0155" rpy="0 0 0"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="left_led_frame" link="head" xyz="-0.01443 0.07452 0.050346" rpy="0 -0.15 0.53"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="right_led_frame" link="head" xyz="-0.01443 -0.07452 0.050346" rpy="0 -0.15 -0.53"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="l_hand_force_torque" link="l_hand" xyz="0 -0.1245 0" rpy="0 0 3.141592"/>
  <!-- lumped sensor link, 0.1 kg -->
  <frame name="r_hand_force_torque" link="r_hand" xyz="0 -0.1245 0" rpy="0 0 3.141592"/>
  <!-- frame of the reference -->
  <frame name="l_hand_mount" link="l_hand" xyz="0 -0.195 0" rpy="0 -1.5707963267948966 3.1415926535897"/>
  <!-- frame of the reference -->
  <frame name="r_hand_mount" link="r_hand" xyz="0 -0.195 0" rpy="0 -1.5707963267948966 3.1415926535897"/>
  <!-- frame of the reference -->
  <frame name="l_foot_sole" link="l_foot" xyz="0.0426 0.0017 -0.07645" rpy="0 0 0"/>
  <!-- frame of the reference -->
  <frame name="r_foot_sole" link="r_foot" xyz="0.0426 -0.0017 -0.07645" rpy="0 0 0"/>
  <!-- frame of the reference -->
  <frame name="l_foot_toe" link="l_foot" xyz="0.1728 0.0017 -0.07645" rpy="0 0 0"/>
  <!-- frame of the reference -->
  <frame name="r_foot_toe" link="r_foot" xyz="0.1728 -0.0017 -0.07645" rpy="0 0 0"/>

  <!-- One transmission per revolute joint; this order is Drake's actuator order. -->
  <transmission name="back_bkz_trans" type="SimpleTransmission">
    <joint name="back_bkz"/>
    <actuator name="back_bkz_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="back_bky_trans" type="SimpleTransmission">
    <joint name="back_bky"/>
    <actuator name="back_bky_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="back_bkx_trans" type="SimpleTransmission">
    <joint name="back_bkx"/>
    <actuator name="back_bkx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_arm_elx_trans" type="SimpleTransmission">
    <joint name="l_arm_elx"/>
    <actuator name="l_arm_elx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_arm_ely_trans" type="SimpleTransmission">
    <joint name="l_arm_ely"/>
    <actuator name="l_arm_ely_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_arm_mwx_trans" type="SimpleTransmission">
    <joint name="l_arm_mwx"/>
    <actuator name="l_arm_mwx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_arm_shx_trans" type="SimpleTransmission">
    <joint name="l_arm_shx"/>
    <actuator name="l_arm_shx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_arm_shz_trans" type="SimpleTransmission">
    <joint name="l_arm_shz"/>
    <actuator name="l_arm_shz_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_arm_uwy_trans" type="SimpleTransmission">
    <joint name="l_arm_uwy"/>
    <actuator name="l_arm_uwy_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_arm_lwy_trans" type="SimpleTransmission">
    <joint name="l_arm_lwy"/>
    <actuator name="l_arm_lwy_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_leg_kny_trans" type="SimpleTransmission">
    <joint name="l_leg_kny"/>
    <actuator name="l_leg_kny_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_leg_akx_trans" type="SimpleTransmission">
    <joint name="l_leg_akx"/>
    <actuator name="l_leg_akx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_leg_hpy_trans" type="SimpleTransmission">
    <joint name="l_leg_hpy"/>
    <actuator name="l_leg_hpy_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_leg_hpx_trans" type="SimpleTransmission">
    <joint name="l_leg_hpx"/>
    <actuator name="l_leg_hpx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_leg_aky_trans" type="SimpleTransmission">
    <joint name="l_leg_aky"/>
    <actuator name="l_leg_aky_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="l_leg_hpz_trans" type="SimpleTransmission">
    <joint name="l_leg_hpz"/>
    <actuator name="l_leg_hpz_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="neck_ay_trans" type="SimpleTransmission">
    <joint name="neck_ay"/>
    <actuator name="neck_ay_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_arm_elx_trans" type="SimpleTransmission">
    <joint name="r_arm_elx"/>
    <actuator name="r_arm_elx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_arm_ely_trans" type="SimpleTransmission">
    <joint name="r_arm_ely"/>
    <actuator name="r_arm_ely_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_arm_mwx_trans" type="SimpleTransmission">
    <joint name="r_arm_mwx"/>
    <actuator name="r_arm_mwx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_arm_shx_trans" type="SimpleTransmission">
    <joint name="r_arm_shx"/>
    <actuator name="r_arm_shx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_arm_shz_trans" type="SimpleTransmission">
    <joint name="r_arm_shz"/>
    <actuator name="r_arm_shz_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_arm_uwy_trans" type="SimpleTransmission">
    <joint name="r_arm_uwy"/>
    <actuator name="r_arm_uwy_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_arm_lwy_trans" type="SimpleTransmission">
    <joint name="r_arm_lwy"/>
    <actuator name="r_arm_lwy_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_leg_kny_trans" type="SimpleTransmission">
    <joint name="r_leg_kny"/>
    <actuator name="r_leg_kny_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_leg_akx_trans" type="SimpleTransmission">
    <joint name="r_leg_akx"/>
    <actuator name="r_leg_akx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_leg_hpy_trans" type="SimpleTransmission">
    <joint name="r_leg_hpy"/>
    <actuator name="r_leg_hpy_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_leg_hpx_trans" type="SimpleTransmission">
    <joint name="r_leg_hpx"/>
    <actuator name="r_leg_hpx_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_leg_aky_trans" type="SimpleTransmission">
    <joint name="r_leg_aky"/>
    <actuator name="r_leg_aky_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission name="r_leg_hpz_trans" type="SimpleTransmission">
    <joint name="r_leg_hpz"/>
    <actuator name="r_leg_hpz_motor"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>

  <!-- The robot does not collide with itself, only with its environment. -->
  <drake:collision_filter_group name="atlas_body">
    <drake:member link="pelvis"/>
    <drake:member link="utorso"/>
    <drake:member link="head"/>
    <drake:member link="l_scap"/>
    <drake:member link="l_uarm"/>
    <drake:member link="l_larm"/>
    <drake:member link="l_hand"/>
    <drake:member link="r_scap"/>
    <drake:member link="r_uarm"/>
    <drake:member link="r_larm"/>
    <drake:member link="r_hand"/>
    <drake:member link="l_uleg"/>
    <drake:member link="l_lleg"/>
    <drake:member link="l_foot"/>
    <drake:member link="r_uleg"/>
    <drake:member link="r_lleg"/>
    <drake:member link="r_foot"/>
    <drake:ignored_collision_filter_group name="atlas_body"/>
  </drake:collision_filter_group>
</robot>
