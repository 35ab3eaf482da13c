<mujoco model="physedit_scene">
  <compiler angle="radian"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.35 0.35 0.35" specular="0.05 0.05 0.05"/>
  </visual>

  <asset>
    <texture type="skybox" colorspace="auto" name="sky" builtin="gradient" rgb1="0.42 0.6 0.85" rgb2="0.93 0.95 0.98" width="512" height="3072"/>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.55 0.6 0.65" rgb2="0.45 0.5 0.55" width="512" height="512"/>
    <material name="ground" texture="grid" texrepeat="10 10" texuniform="true" reflectance="0.1"/>
  </asset>

  <worldbody>
    <geom name="ground" size="0 0 0.05" type="plane" contype="0" material="ground"/>
    <light name="sun" pos="0 0 6" dir="0.276172 0.276172 -0.920575" diffuse="0.6 0.6 0.58" specular="0.15 0.15 0.15" type="directional"/>
    <light name="fill" castshadow="false" pos="0 0 6" dir="-0.398015 -0.597022 -0.696526" diffuse="0.25 0.25 0.27" specular="0 0 0" type="directional"/>
    <body name="Hips">
      <inertial pos="0 0 0" mass="0.515137" diaginertia="2.06055e-05 2.06055e-05 2.06055e-05"/>
      <joint name="Hips" type="free"/>
      <camera name="side" quat="0.707107 0.707107 0 0" pos="0 -4 0.3" mode="trackcom"/>
      <body name="LHipJoint">
        <inertial pos="0.0467569 -0.0176324 -0.0508796" quat="0.684406 0.184396 0.393969 0.585128" mass="3.6737" diaginertia="0.0282668 0.0257515 0.0226897"/>
        <joint name="LHipJoint" type="ball" range="0 0.523599" limited="true"/>
        <geom name="LHipJoint_bone0" size="0.0957205" pos="0.0467569 -0.0176324 -0.0508796" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
        <body name="LeftUpLeg" pos="0.0935138 -0.0352648 -0.101759">
          <inertial pos="0.0600317 0 -0.164936" quat="0.984808 0 -0.173648 0" mass="9.912" diaginertia="0.197108 0.197108 0.0404282"/>
          <joint name="LeftUpLeg" type="ball" range="0 2.61799" limited="true"/>
          <geom name="LeftUpLeg_bone0" size="0.101732 0.0562899" pos="0.0540465 0 -0.148492" quat="0.984808 0 -0.173648 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
          <geom name="LeftUpLeg_bone0_distal" size="0.0661257 0.0740929" pos="0.09864 0 -0.271012" quat="0.984808 0 -0.173648 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
          <body name="LeftLeg" pos="0.146598 0 -0.402774">
            <inertial pos="0.0627292 0 -0.172347" quat="0.698252 -0.122454 -0.123121 0.694471" mass="3.031" diaginertia="0.0333447 0.031794 0.00544027"/>
            <joint name="LeftLeg" type="ball" range="0 2.79253" limited="true"/>
            <geom name="LeftLeg_bone0" size="0.0587318 0.0734642" pos="0.0452137 0 -0.124224" quat="0.984808 0 -0.173648 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
            <geom name="LeftLeg_bone0_distal" size="0.0352391 0.0852105" pos="0.0994837 0 -0.273329" quat="0.984808 0 -0.173648 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
            <body name="LeftFoot" pos="0.14068 0 -0.386515">
              <inertial pos="0.00556091 -0.0299074 -0.0152784" quat="0.5 0.5 -0.5 0.5" mass="0.713425" diaginertia="0.00156811 0.00142509 0.00036505"/>
              <joint name="LeftFoot" type="ball" range="0 1.5708" limited="true"/>
              <geom name="LeftFoot_sole" size="0.0912117 0.0465913 0.0162589" pos="0.00556091 -0.0299074 -0.0152784" quat="0.696364 0.122788 -0.122788 -0.696364" type="box" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
              <body name="LeftToeBase" pos="0.0111218 -0.121119 -0.0305568">
                <inertial pos="-0.0034202 -0.0313969 0.00939693" quat="0.5 0.5 -0.5 0.5" mass="0.245575" diaginertia="6.39567e-05 5.81235e-05 1.48889e-05"/>
                <joint name="LeftToeBase" type="ball" range="0 1.5708" limited="true"/>
                <geom name="LeftToeBase_sole" size="0.0313969 0.0465913 0.01" pos="-0.0034202 -0.0313969 0.00939693" quat="0.696364 0.122788 -0.122788 -0.696364" type="box" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="RHipJoint">
        <inertial pos="-0.0454575 -0.0176321 -0.0508796" quat="0.402366 0.583531 0.680592 0.18544" mass="3.63016" diaginertia="0.0272737 0.0248468 0.0218926"/>
        <joint name="RHipJoint" type="ball" range="0 0.523599" limited="true"/>
        <geom name="RHipJoint_bone0" size="0.0953409" pos="-0.0454575 -0.0176321 -0.0508796" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
        <body name="RightUpLeg" pos="-0.0909151 -0.0352642 -0.101759">
          <inertial pos="-0.0599813 0 -0.164798" quat="0.984808 0 0.173648 0" mass="9.912" diaginertia="0.196777 0.196777 0.0403604"/>
          <joint name="RightUpLeg" type="ball" range="0 2.61799" limited="true"/>
          <geom name="RightUpLeg_bone0" size="0.101775 0.0561785" pos="-0.0540231 0 -0.148427" quat="0.984808 0 0.173648 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
          <geom name="RightUpLeg_bone0_distal" size="0.0661535 0.0739891" pos="-0.098543 0 -0.270745" quat="0.984808 0 0.173648 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
          <body name="RightLeg" pos="-0.146474 0 -0.402436">
            <inertial pos="-0.062111 0 -0.170649" quat="0.698252 0.122454 0.12312 0.694471" mass="3.031" diaginertia="0.0326909 0.0311706 0.00533361"/>
            <joint name="RightLeg" type="ball" range="0 2.79253" limited="true"/>
            <geom name="RightLeg_bone0" size="0.0590233 0.0723054" pos="-0.044917 0 -0.123409" quat="0.984808 0 0.173648 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
            <geom name="RightLeg_bone0_distal" size="0.035414 0.08411" pos="-0.0984141 0 -0.270391" quat="0.984808 0 0.173648 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
            <body name="RightFoot" pos="-0.139294 0 -0.382707">
              <inertial pos="-0.00649788 -0.029649 -0.0178528" quat="0.5 0.5 -0.5 0.5" mass="0.712041" diaginertia="0.00155047 0.00140906 0.000360944"/>
              <joint name="RightFoot" type="ball" range="0 1.5708" limited="true"/>
              <geom name="RightFoot_sole" size="0.0907853 0.0464636 0.0189986" pos="-0.00649788 -0.029649 -0.0178528" quat="0.696364 -0.122788 0.122788 -0.696364" type="box" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
              <body name="RightToeBase" pos="-0.0129958 -0.120434 -0.0357056">
                <inertial pos="0.0034202 -0.0314873 0.00939693" quat="0.5 0.5 -0.5 0.5" mass="0.246959" diaginertia="6.46874e-05 5.87876e-05 1.5059e-05"/>
                <joint name="RightToeBase" type="ball" range="0 1.5708" limited="true"/>
                <geom name="RightToeBase_sole" size="0.0314873 0.0464636 0.01" pos="0.0034202 -0.0314873 0.00939693" quat="0.696364 -0.122788 0.122788 -0.696364" type="box" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="LowerBack">
        <inertial pos="0.00060856 0.0043794 0.0637576" quat="0.515864 0.48624 0.517828 0.478862" mass="11.431" diaginertia="0.0358853 0.033831 0.0226579"/>
        <joint name="LowerBack" type="ball" range="0 1.0472" limited="true"/>
        <geom name="LowerBack_bone0" size="0.139744" pos="0.000553438 0.00398272 0.0579826" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
        <body name="Spine" pos="0.00110688 0.00796544 0.115965">
          <inertial pos="0.000288149 0.00167104 0.0582608" quat="0.507192 0.495284 0.507042 0.490264" mass="2.38508" diaginertia="0.0166154 0.0140752 0.00668029"/>
          <joint name="Spine" type="ball" range="0 1.0472" limited="true"/>
          <geom name="Spine_bone0" size="0.0828841" pos="0.000288149 0.00167104 0.0582608" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
          <body name="Spine1" pos="0.000576298 0.00334208 0.116522">
            <inertial pos="0 0 0" mass="0.409206" diaginertia="1.63682e-05 1.63682e-05 1.63682e-05"/>
            <joint name="Spine1" type="ball" range="0 1.0472" limited="true"/>
            <body name="Neck">
              <inertial pos="0.000201224 -0.0042243 0.0442273" quat="0.998861 0.0475883 0.00238285 -0.00242862" mass="1.60507" diaginertia="0.00179169 0.00166075 0.00123366"/>
              <joint name="Neck" type="ball" range="0 1.5708" limited="true"/>
              <geom name="Neck_bone0" size="0.0726331" pos="0.000201224 -0.0042243 0.0442273" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
              <body name="Neck1" pos="0.000402449 -0.0084486 0.0884547">
                <inertial pos="0.00096774 0.00282392 0.0440382" quat="0.999423 -0.0320387 0.0108758 -0.00289567" mass="1.5946" diaginertia="0.00175686 0.00162847 0.00120968"/>
                <joint name="Neck1" type="ball" range="0 1.5708" limited="true"/>
                <geom name="Neck1_bone0" size="0.0724749" pos="0.00096774 0.00282392 0.0440382" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                <body name="Head" pos="0.00193548 0.00564783 0.0880765">
                  <inertial pos="0.0003683 0.0014859 0.045878" quat="0.999858 -0.0161977 0.00396989 -0.00261414" mass="1.65834" diaginertia="0.00197606 0.00183165 0.00136061"/>
                  <joint name="Head" type="ball" range="0 1.5708" limited="true"/>
                  <geom name="Head_bone0" size="0.0734279" pos="0.0003683 0.0014859 0.045878" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                </body>
              </body>
            </body>
            <body name="LeftShoulder">
              <inertial pos="0.0999645 0.00490051 0.025523" quat="0.423696 0.443577 -0.544756 0.571806" mass="4.2266" diaginertia="0.0924643 0.0783283 0.0371757"/>
              <joint name="LeftShoulder" type="ball" range="0 0.785398" limited="true"/>
              <geom name="LeftShoulder_bone0" size="0.0974773 0.00581043" pos="0.0999645 0.00490051 0.025523" quat="0.613553 0.0386643 -0.788707 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
              <body name="LeftArm" pos="0.199929 0.00980101 0.0510461">
                <inertial pos="0.158505 0 0" quat="0 0.707107 0 0.707107" mass="1.897" diaginertia="0.0116195 0.0103515 0.00357119"/>
                <joint name="LeftArm" type="ball" range="0 3.14159" limited="true"/>
                <geom name="LeftArm_bone0" size="0.0517838 0.0427605" pos="0.0945443 0 0" quat="0.707107 0 -0.707107 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                <geom name="LeftArm_bone0_distal" size="0.041427 0.0479389" pos="0.185244 0 0" quat="0.707107 0 -0.707107 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                <body name="LeftForeArm" pos="0.27461 0 0">
                  <inertial pos="0.0866323 0 0" quat="0 0.707107 0 0.707107" mass="1.134" diaginertia="0.00309884 0.00285675 0.000595595"/>
                  <joint name="LeftForeArm" type="ball" range="0 2.79253" limited="true"/>
                  <geom name="LeftForeArm_bone0" size="0.0529402 0.0208803" pos="0.0738205 0 0" quat="0.707107 0 -0.707107 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                  <geom name="LeftForeArm_bone0_distal" size="0.0317641 0.0314683" pos="0.126169 0 0" quat="0.707107 0 -0.707107 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                  <body name="LeftHand" pos="0.189402 0 0">
                    <inertial pos="0 0 0" mass="0.0653862" diaginertia="2.61545e-06 2.61545e-06 2.61545e-06"/>
                    <joint name="LeftHand" type="ball" range="0 1.74533" limited="true"/>
                    <body name="LeftFingerBase">
                      <inertial pos="0.0186597 0 0" quat="0 0.707107 0 0.707107" mass="0.122009" diaginertia="6.7016e-05 4.47192e-05 2.73242e-05"/>
                      <joint name="LeftFingerBase" type="ball" range="0 2.0944" limited="true"/>
                      <geom name="LeftFingerBase_bone0" size="0.0307681" pos="0.0186597 0 0" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                      <body name="LeftHandIndex1" pos="0.0373194 0 0">
                        <inertial pos="0.0150441 0 0" quat="0 0.707107 0 0.707107" mass="0.0983678" diaginertia="3.5121e-05 2.34359e-05 1.43198e-05"/>
                        <joint name="LeftHandIndex1" type="ball" range="0 2.0944" limited="true"/>
                        <geom name="LeftHandIndex1_bone0" size="0.0286366" pos="0.0150441 0 0" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                      </body>
                    </body>
                    <body name="LThumb">
                      <inertial pos="0.0152739 -0.0152739 0" quat="0.270598 0.653281 -0.270598 0.653281" mass="0.141237" diaginertia="0.000103958 6.93701e-05 4.23864e-05"/>
                      <joint name="LThumb" type="ball" range="0 2.0944" limited="true"/>
                      <geom name="LThumb_bone0" size="0.0323063" pos="0.0152739 -0.0152739 0" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
            <body name="RightShoulder">
              <inertial pos="-0.0987219 0.00920496 0.0214472" quat="0.574705 0.525181 -0.463772 0.422866" mass="4.15112" diaginertia="0.0875986 0.0742065 0.0352195"/>
              <joint name="RightShoulder" type="ball" range="0 0.785398" limited="true"/>
              <geom name="RightShoulder_bone0" size="0.0980137 0.00342949" pos="-0.0987219 0.00920496 0.0214472" quat="0.627925 0.0722539 0.774913 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
              <body name="RightArm" pos="-0.197444 0.0184099 0.0428944">
                <inertial pos="-0.163762 0 0" quat="0 0.707107 0 0.707107" mass="1.897" diaginertia="0.0124031 0.0110495 0.00381201"/>
                <joint name="RightArm" type="ball" range="0 3.14159" limited="true"/>
                <geom name="RightArm_bone0" size="0.0509458 0.0454564" pos="-0.0964023 0 0" quat="0.707107 0 0.707107 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                <geom name="RightArm_bone0_distal" size="0.0407567 0.050551" pos="-0.19241 0 0" quat="0.707107 0 0.707107 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                <body name="RightForeArm" pos="-0.283717 0 0">
                  <inertial pos="-0.0868587 0 0" quat="0 0.707107 0 0.707107" mass="1.134" diaginertia="0.00311505 0.0028717 0.000598712"/>
                  <joint name="RightForeArm" type="ball" range="0 2.79253" limited="true"/>
                  <geom name="RightForeArm_bone0" size="0.0528711 0.0210386" pos="-0.0739097 0 0" quat="0.707107 0 0.707107 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                  <geom name="RightForeArm_bone0_distal" size="0.0317227 0.0316128" pos="-0.126561 0 0" quat="0.707107 0 0.707107 0" type="capsule" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                  <body name="RightHand" pos="-0.189897 0 0">
                    <inertial pos="0 0 0" mass="0.0600605" diaginertia="2.40242e-06 2.40242e-06 2.40242e-06"/>
                    <joint name="RightHand" type="ball" range="0 1.74533" limited="true"/>
                    <body name="RightFingerBase">
                      <inertial pos="-0.0206138 0 0" quat="0 0.707107 0 0.707107" mass="0.123808" diaginertia="8.29931e-05 5.53806e-05 3.38385e-05"/>
                      <joint name="RightFingerBase" type="ball" range="0 2.0944" limited="true"/>
                      <geom name="RightFingerBase_bone0" size="0.0309186" pos="-0.0206138 0 0" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                      <body name="RightHandIndex1" pos="-0.0412276 0 0">
                        <inertial pos="-0.0166192 0 0" quat="0 0.707107 0 0.707107" mass="0.0998159" diaginertia="4.34911e-05 2.90212e-05 1.77325e-05"/>
                        <joint name="RightHandIndex1" type="ball" range="0 2.0944" limited="true"/>
                        <geom name="RightHandIndex1_bone0" size="0.0287764" pos="-0.0166192 0 0" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
                      </body>
                    </body>
                    <body name="RThumb">
                      <inertial pos="-0.0168729 -0.0168729 0" quat="0.653281 0.270598 -0.653281 0.270598" mass="0.143316" diaginertia="0.000128732 8.59015e-05 5.24874e-05"/>
                      <joint name="RThumb" type="ball" range="0 2.0944" limited="true"/>
                      <geom name="RThumb_bone0" size="0.032464" pos="-0.0168729 -0.0168729 0" conaffinity="0" rgba="0.85 0.7 0.55 1"/>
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

  <actuator>
    <general name="LHipJoint_x" joint="LHipJoint" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="LHipJoint_y" joint="LHipJoint" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="LHipJoint_z" joint="LHipJoint" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="LeftUpLeg_x" joint="LeftUpLeg" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="LeftUpLeg_y" joint="LeftUpLeg" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="LeftUpLeg_z" joint="LeftUpLeg" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="LeftLeg_x" joint="LeftLeg" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="LeftLeg_y" joint="LeftLeg" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="LeftLeg_z" joint="LeftLeg" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="LeftFoot_x" joint="LeftFoot" ctrlrange="-1 1" ctrllimited="true" gear="250"/>
    <general name="LeftFoot_y" joint="LeftFoot" ctrlrange="-1 1" ctrllimited="true" gear="0 250"/>
    <general name="LeftFoot_z" joint="LeftFoot" ctrlrange="-1 1" ctrllimited="true" gear="0 0 250"/>
    <general name="LeftToeBase_x" joint="LeftToeBase" ctrlrange="-1 1" ctrllimited="true" gear="60"/>
    <general name="LeftToeBase_y" joint="LeftToeBase" ctrlrange="-1 1" ctrllimited="true" gear="0 60"/>
    <general name="LeftToeBase_z" joint="LeftToeBase" ctrlrange="-1 1" ctrllimited="true" gear="0 0 60"/>
    <general name="RHipJoint_x" joint="RHipJoint" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="RHipJoint_y" joint="RHipJoint" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="RHipJoint_z" joint="RHipJoint" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="RightUpLeg_x" joint="RightUpLeg" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="RightUpLeg_y" joint="RightUpLeg" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="RightUpLeg_z" joint="RightUpLeg" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="RightLeg_x" joint="RightLeg" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="RightLeg_y" joint="RightLeg" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="RightLeg_z" joint="RightLeg" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="RightFoot_x" joint="RightFoot" ctrlrange="-1 1" ctrllimited="true" gear="250"/>
    <general name="RightFoot_y" joint="RightFoot" ctrlrange="-1 1" ctrllimited="true" gear="0 250"/>
    <general name="RightFoot_z" joint="RightFoot" ctrlrange="-1 1" ctrllimited="true" gear="0 0 250"/>
    <general name="RightToeBase_x" joint="RightToeBase" ctrlrange="-1 1" ctrllimited="true" gear="60"/>
    <general name="RightToeBase_y" joint="RightToeBase" ctrlrange="-1 1" ctrllimited="true" gear="0 60"/>
    <general name="RightToeBase_z" joint="RightToeBase" ctrlrange="-1 1" ctrllimited="true" gear="0 0 60"/>
    <general name="LowerBack_x" joint="LowerBack" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="LowerBack_y" joint="LowerBack" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="LowerBack_z" joint="LowerBack" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="Spine_x" joint="Spine" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="Spine_y" joint="Spine" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="Spine_z" joint="Spine" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="Spine1_x" joint="Spine1" ctrlrange="-1 1" ctrllimited="true" gear="300"/>
    <general name="Spine1_y" joint="Spine1" ctrlrange="-1 1" ctrllimited="true" gear="0 300"/>
    <general name="Spine1_z" joint="Spine1" ctrlrange="-1 1" ctrllimited="true" gear="0 0 300"/>
    <general name="Neck_x" joint="Neck" ctrlrange="-1 1" ctrllimited="true" gear="100"/>
    <general name="Neck_y" joint="Neck" ctrlrange="-1 1" ctrllimited="true" gear="0 100"/>
    <general name="Neck_z" joint="Neck" ctrlrange="-1 1" ctrllimited="true" gear="0 0 100"/>
    <general name="Neck1_x" joint="Neck1" ctrlrange="-1 1" ctrllimited="true" gear="100"/>
    <general name="Neck1_y" joint="Neck1" ctrlrange="-1 1" ctrllimited="true" gear="0 100"/>
    <general name="Neck1_z" joint="Neck1" ctrlrange="-1 1" ctrllimited="true" gear="0 0 100"/>
    <general name="Head_x" joint="Head" ctrlrange="-1 1" ctrllimited="true" gear="100"/>
    <general name="Head_y" joint="Head" ctrlrange="-1 1" ctrllimited="true" gear="0 100"/>
    <general name="Head_z" joint="Head" ctrlrange="-1 1" ctrllimited="true" gear="0 0 100"/>
    <general name="LeftShoulder_x" joint="LeftShoulder" ctrlrange="-1 1" ctrllimited="true" gear="150"/>
    <general name="LeftShoulder_y" joint="LeftShoulder" ctrlrange="-1 1" ctrllimited="true" gear="0 150"/>
    <general name="LeftShoulder_z" joint="LeftShoulder" ctrlrange="-1 1" ctrllimited="true" gear="0 0 150"/>
    <general name="LeftArm_x" joint="LeftArm" ctrlrange="-1 1" ctrllimited="true" gear="150"/>
    <general name="LeftArm_y" joint="LeftArm" ctrlrange="-1 1" ctrllimited="true" gear="0 150"/>
    <general name="LeftArm_z" joint="LeftArm" ctrlrange="-1 1" ctrllimited="true" gear="0 0 150"/>
    <general name="LeftForeArm_x" joint="LeftForeArm" ctrlrange="-1 1" ctrllimited="true" gear="100"/>
    <general name="LeftForeArm_y" joint="LeftForeArm" ctrlrange="-1 1" ctrllimited="true" gear="0 100"/>
    <general name="LeftForeArm_z" joint="LeftForeArm" ctrlrange="-1 1" ctrllimited="true" gear="0 0 100"/>
    <general name="LeftHand_x" joint="LeftHand" ctrlrange="-1 1" ctrllimited="true" gear="40"/>
    <general name="LeftHand_y" joint="LeftHand" ctrlrange="-1 1" ctrllimited="true" gear="0 40"/>
    <general name="LeftHand_z" joint="LeftHand" ctrlrange="-1 1" ctrllimited="true" gear="0 0 40"/>
    <general name="LeftFingerBase_x" joint="LeftFingerBase" ctrlrange="-1 1" ctrllimited="true" gear="10"/>
    <general name="LeftFingerBase_y" joint="LeftFingerBase" ctrlrange="-1 1" ctrllimited="true" gear="0 10"/>
    <general name="LeftFingerBase_z" joint="LeftFingerBase" ctrlrange="-1 1" ctrllimited="true" gear="0 0 10"/>
    <general name="LeftHandIndex1_x" joint="LeftHandIndex1" ctrlrange="-1 1" ctrllimited="true" gear="10"/>
    <general name="LeftHandIndex1_y" joint="LeftHandIndex1" ctrlrange="-1 1" ctrllimited="true" gear="0 10"/>
    <general name="LeftHandIndex1_z" joint="LeftHandIndex1" ctrlrange="-1 1" ctrllimited="true" gear="0 0 10"/>
    <general name="LThumb_x" joint="LThumb" ctrlrange="-1 1" ctrllimited="true" gear="10"/>
    <general name="LThumb_y" joint="LThumb" ctrlrange="-1 1" ctrllimited="true" gear="0 10"/>
    <general name="LThumb_z" joint="LThumb" ctrlrange="-1 1" ctrllimited="true" gear="0 0 10"/>
    <general name="RightShoulder_x" joint="RightShoulder" ctrlrange="-1 1" ctrllimited="true" gear="150"/>
    <general name="RightShoulder_y" joint="RightShoulder" ctrlrange="-1 1" ctrllimited="true" gear="0 150"/>
    <general name="RightShoulder_z" joint="RightShoulder" ctrlrange="-1 1" ctrllimited="true" gear="0 0 150"/>
    <general name="RightArm_x" joint="RightArm" ctrlrange="-1 1" ctrllimited="true" gear="150"/>
    <general name="RightArm_y" joint="RightArm" ctrlrange="-1 1" ctrllimited="true" gear="0 150"/>
    <general name="RightArm_z" joint="RightArm" ctrlrange="-1 1" ctrllimited="true" gear="0 0 150"/>
    <general name="RightForeArm_x" joint="RightForeArm" ctrlrange="-1 1" ctrllimited="true" gear="100"/>
    <general name="RightForeArm_y" joint="RightForeArm" ctrlrange="-1 1" ctrllimited="true" gear="0 100"/>
    <general name="RightForeArm_z" joint="RightForeArm" ctrlrange="-1 1" ctrllimited="true" gear="0 0 100"/>
    <general name="RightHand_x" joint="RightHand" ctrlrange="-1 1" ctrllimited="true" gear="40"/>
    <general name="RightHand_y" joint="RightHand" ctrlrange="-1 1" ctrllimited="true" gear="0 40"/>
    <general name="RightHand_z" joint="RightHand" ctrlrange="-1 1" ctrllimited="true" gear="0 0 40"/>
    <general name="RightFingerBase_x" joint="RightFingerBase" ctrlrange="-1 1" ctrllimited="true" gear="10"/>
    <general name="RightFingerBase_y" joint="RightFingerBase" ctrlrange="-1 1" ctrllimited="true" gear="0 10"/>
    <general name="RightFingerBase_z" joint="RightFingerBase" ctrlrange="-1 1" ctrllimited="true" gear="0 0 10"/>
    <general name="RightHandIndex1_x" joint="RightHandIndex1" ctrlrange="-1 1" ctrllimited="true" gear="10"/>
    <general name="RightHandIndex1_y" joint="RightHandIndex1" ctrlrange="-1 1" ctrllimited="true" gear="0 10"/>
    <general name="RightHandIndex1_z" joint="RightHandIndex1" ctrlrange="-1 1" ctrllimited="true" gear="0 0 10"/>
    <general name="RThumb_x" joint="RThumb" ctrlrange="-1 1" ctrllimited="true" gear="10"/>
    <general name="RThumb_y" joint="RThumb" ctrlrange="-1 1" ctrllimited="true" gear="0 10"/>
    <general name="RThumb_z" joint="RThumb" ctrlrange="-1 1" ctrllimited="true" gear="0 0 10"/>
  </actuator>
</mujoco>
