<!-- The eye-contact scene: the robot head (head/head.xml) and a standing mannequin
     (human/human.xml) face each other at conversational distance, 1.2 m eye to eye
     (the paper's participant stands at a marked spot in front of the robot).
     Nothing in the scene touches anything else: the visual geoms have contype 0,
     and the collision geoms only meet the floor.

     Each model is self-contained (its own materials and meshdir) and loads alone;
     this file composes them and adds the floor, the light, the scene camera, the
     gaze sensors and the home keyframe. -->
<mujoco model="hri_scene">
  <compiler angle="radian" autolimits="true"/>
  <!-- 500 Hz: the fastest joint (eyelid, ~100 rad/s closed loop) is still well
       resolved (omega*dt = 0.2); see hri_sim/world.py for the measurements. -->
  <option timestep="0.002" integrator="implicitfast">
    <!-- Nothing here ever touches anything (see above), so collision detection is
         off: it was about a seventh of each physics step for no contact. Remove this
         flag in a scene where bodies can touch (a free object, a hand, a table). -->
    <flag contact="disable"/>
  </option>
  <!-- Fixes the extent so that the znear fraction in common/visual.xml is known. -->
  <statistic center="0.69 0 1.3" extent="1.5"/>

  <include file="common/visual.xml"/>
  <include file="head/head.xml"/>
  <include file="human/human.xml"/>
  <!-- MuJoCo resolves mesh files of included models from this file's folder: the
       head's meshes are in head/assets (head.xml alone says meshdir="assets"). -->
  <compiler meshdir="head/assets"/>

  <worldbody>
    <light name="key" pos="0.69 -0.8 3.0" dir="0 0.3 -1" directional="true"
           diffuse="0.55 0.55 0.55" specular="0.1 0.1 0.1" castshadow="false"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="1" conaffinity="1"
          group="2"/>
    <!-- A marked spot where the participant stands. -->
    <geom name="floor_mark" type="cylinder" size="0.25 0.0005" pos="1.38 0 0.0005"
          rgba="0.85 0.75 0.25 1" contype="0" conaffinity="0" group="2"/>
    <!-- Side view of both faces, from the robot's right. -->
    <camera name="scene" pos="0.69 -2.3 1.75" xyaxes="1 0 0 0 0.1580 0.9874" fovy="40"/>
  </worldbody>

  <!-- Gaze measurements, sampled every physics step (hri_sim/world.py GAZE_SENSORS):
       each camera's z axis (it looks along -z) and position, and the eye centres;
       then the upper lids' and the eyes' tilt angles (LID_SENSORS), from which the
       person's view of the robot's pupils is judged (open or covered by a lid). -->
  <sensor>
    <framezaxis name="left_eye_zaxis" objtype="camera" objname="left_eye"/>
    <framezaxis name="right_eye_zaxis" objtype="camera" objname="right_eye"/>
    <framezaxis name="human_view_zaxis" objtype="camera" objname="human_view"/>
    <framepos name="left_eye_pos" objtype="camera" objname="left_eye"/>
    <framepos name="right_eye_pos" objtype="camera" objname="right_eye"/>
    <framepos name="human_view_pos" objtype="camera" objname="human_view"/>
    <framepos name="human_eyes_pos" objtype="site" objname="human_eyes"/>
    <framepos name="left_eye_center_pos" objtype="site" objname="left_eye_center"/>
    <framepos name="right_eye_center_pos" objtype="site" objname="right_eye_center"/>
    <!-- The robot's joint angles: first the upper lids' and the eyes' tilt (whether a
         lid covers a pupil, every physics step: hri_sim/physics/world.py LID_SENSORS),
         then the rest, for an analysis of its motion at the physics rate
         (hri_sim/physics/gaze_trace.py: the head's share of a gaze shift and the
         blinks that come with it). -->
    <jointpos name="left_upper_lid_q" joint="left_upper_lid"/>
    <jointpos name="right_upper_lid_q" joint="right_upper_lid"/>
    <jointpos name="left_eye_tilt_q" joint="left_eye_tilt"/>
    <jointpos name="right_eye_tilt_q" joint="right_eye_tilt"/>
    <jointpos name="neck_pan_q" joint="neck_pan"/>
    <jointpos name="neck_tilt_q" joint="neck_tilt"/>
    <jointpos name="left_eye_pan_q" joint="left_eye_pan"/>
    <jointpos name="right_eye_pan_q" joint="right_eye_pan"/>
  </sensor>

  <keyframe>
    <!-- The robot faces the mannequin's eyes (1.2 m ahead, 0.10 m higher: neck
         tilted up 4.1 deg) with its eyes converged on them (1.5 deg each), lids
         open; the mannequin faces the robot's eyes. Order: neck_pan neck_tilt,
         left eye pan tilt, right eye pan tilt, upper lids left right, human neck
         pan tilt. From controllers.gaze for this geometry; tests/test_mjcf_scene.py
         checks that both look at each other. -->
    <key name="home" qpos="0 0.0724  -0.0261 0 0.0261 0  0 0  0 -0.0724"/>
  </keyframe>
</mujoco>
