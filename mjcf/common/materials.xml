<!-- Materials shared by the head, the mannequin and the scene. Included once, by
     scene.xml. Every material is matte (reflectance 0: no reflection pass). -->
<mujoco model="common_materials">
  <asset>
    <!-- Robot head: a pale skin-toned shell, so the lids (same tone) read as skin. -->
    <material name="robot_skin" rgba="0.86 0.70 0.60 1" specular="0.2" shininess="0.2"/>
    <material name="robot_lid" rgba="0.80 0.58 0.48 1" specular="0.1" shininess="0.1"/>
    <material name="robot_shell" rgba="0.30 0.32 0.36 1" specular="0.3" shininess="0.3"/>
    <material name="robot_metal" rgba="0.55 0.56 0.58 1" specular="0.4" shininess="0.4"/>
    <!-- Eyes (both bodies). -->
    <material name="sclera" rgba="0.95 0.95 0.93 1" specular="0.5" shininess="0.6"/>
    <material name="iris_brown" rgba="0.35 0.20 0.10 1"/>
    <material name="iris_blue" rgba="0.20 0.35 0.55 1"/>
    <material name="pupil" rgba="0.02 0.02 0.02 1"/>
    <!-- Mannequin. -->
    <material name="human_skin" rgba="0.76 0.57 0.45 1" specular="0.1" shininess="0.1"/>
    <material name="human_hair" rgba="0.18 0.12 0.08 1"/>
    <material name="human_shirt" rgba="0.25 0.40 0.55 1"/>
    <material name="human_trousers" rgba="0.20 0.20 0.24 1"/>
    <material name="human_shoes" rgba="0.10 0.10 0.10 1"/>
  </asset>
</mujoco>
