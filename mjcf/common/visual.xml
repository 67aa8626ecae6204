<!-- Render settings for fast offscreen data frames (320x240, software EGL):
     no multisampling (offsamples 0), no shadow map (shadowsize 0), no reflections
     (all materials have reflectance 0), a plain floor and a plain background.
     znear and zfar are fractions of the model extent (1.5 m, set in scene.xml):
     the near plane at 0.75 mm lets the eye cameras, which sit at the cornea, see
     a closed upper lid 1.4 mm in front of them; 24-bit depth still resolves
     ~0.1 mm at the mannequin's distance. -->
<mujoco model="common_visual">
  <visual>
    <global offwidth="640" offheight="480"/>
    <!-- 16x8 tessellation of round geoms (MuJoCo default 28x16): indistinguishable at
         320x240, about 25 % faster to rasterise in software. -->
    <quality shadowsize="0" offsamples="0" numslices="16" numstacks="8"/>
    <map znear="0.0005" zfar="10"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
    <rgba haze="0.75 0.80 0.85 1"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="flat" rgb1="0.78 0.82 0.86" rgb2="0.78 0.82 0.86"
             width="8" height="8"/>
    <texture name="floor_grid" type="2d" builtin="checker" rgb1="0.62 0.60 0.56"
             rgb2="0.56 0.54 0.50" width="64" height="64"/>
    <material name="floor" texture="floor_grid" texrepeat="4 4" texuniform="true"/>
  </asset>
</mujoco>
