# REEM-C, converted from the RBDL model (reemc.lua) and robot.yaml of eurobench eb_hum_bench (tests/reemc_conf, BSD-2-Clause).
# mass: the real robot (used for normalisation); reemc_identified.urdf sums to 77.59998 kg (reemc.urdf, Lua: 68.61622 kg).
# base_link: columns of the floating base in pos/vel/acc.csv: translation (world) then
#   Euler angles rz, ry, rx with R_world_base = Rz(rz) Ry(ry) Rx(rx) (intrinsic z-y-x).
# foot_l/foot_r/torso_link name the JOINT whose child link is meant (eb_hum_bench usage).
# sole_shape_*, sole_pos: in the foot link frame (x down, y left, z forward) [m];
#   the URDF also has left_sole_link/right_sole_link at sole_pos with z up, x forward.
robotname: 'reemc'
robotmodel: 'reemc_identified.urdf'
modelformat: 'urdf'
base_link: ['base_link_tx', 'base_link_ty', 'base_link_tz', 'base_link_rz', 'base_link_ry', 'base_link_rx']
base_rotation_order: 'zyx'
leg_length: 0.85853
knee_height: 0.415
mass: 77.5
gravity: [0.0, 0.0, -9.81]
foot_l: 'leg_left_6_joint'
foot_r: 'leg_right_6_joint'
torso_link: 'torso_1_joint'
sole_shape_l: [[0.12, 0.08, -0.09], [0.12, 0.08, 0.12], [0.12, -0.06, 0.12], [0.12, -0.06, -0.09]]
sole_shape_r: [[0.12, -0.08, -0.09], [0.12, -0.08, 0.12], [0.12, 0.06, 0.12], [0.12, 0.06, -0.09]]
sole_pos: [0.12, 0.0, 0.0]
sole_frame_l: 'left_sole_link'
sole_frame_r: 'right_sole_link'
# Usable base of support (the sit-to-stand paper: 15.5 x 10.6 cm per foot, smaller than the soles),
# in the foot link frame like sole_shape_*; placement fitted to the original tool's BoS distances
# (docs/pi_core.md). Without these keys the full soles are the base of support.
bos_polygon_l: [[0.12, 0.063, -0.08], [0.12, 0.063, 0.075], [0.12, -0.043, 0.075], [0.12, -0.043, -0.08]]
bos_polygon_r: [[0.12, -0.063, -0.08], [0.12, -0.063, 0.075], [0.12, 0.043, 0.075], [0.12, 0.043, -0.08]]
# Seat contact of the wrench-cone margin while the chair carries load: one point on each thigh link
# (leg_*_3_link: x from the hip to the knee, z the pitch axis), 9.1 cm along the thigh from the hip
# and 6.6 cm below its axis: fitted so that it lies at both trials' chair heights and ankle
# distances (docs/protocols.md, "The two REEM-C trials").
chair_contact: {frames: [leg_left_3_link, leg_right_3_link], point: [0.091, 0.066, 0.0]}

# Series-elastic drives and their controller (simulation/controllers/series_elastic.py,
# Spyrakos-Papastavridis et al.), for run_pi lyapunov_margin; commands are motor torques
# (voltage_to_torque = 1). Schema: pi_algorithms/stability/lyapunov.py.
compliance:
  joints: ["leg_left_3_joint", "leg_left_4_joint", "leg_left_5_joint", "leg_right_3_joint", "leg_right_4_joint", "leg_right_5_joint"]  # joints driven through a motor and a spring (eq. 1)
  stiffness: [8000.0, 8000.0, 8000.0, 8000.0, 8000.0, 8000.0]  # P, spring stiffness [N m/rad]
  motor_inertia: [0.3, 0.3, 0.3, 0.3, 0.3, 0.3]  # J, rotor inertia [kg m^2] (eq. 2)
  kp_motor: [8000.0, 8000.0, 8000.0, 8000.0, 8000.0, 8000.0]  # K_m1, motor position gain [N m/rad] (eq. 5, torque level)
  kd_motor: [40.0, 40.0, 40.0, 40.0, 40.0, 40.0]  # K_m2, motor velocity gain [N m s/rad] (eq. 5)
  kd_link: [2.0, 2.0, 2.0, 2.0, 2.0, 2.0]  # K_j2, link velocity gain [N m s/rad] (eq. 5)
  ankle_joints: ["leg_left_5_joint", "leg_right_5_joint"]  # G: the ankle DoF's drives (eq. 36)
  dofs: [["leg_left_5_joint", "leg_right_5_joint"], ["leg_left_4_joint", "leg_right_4_joint"], ["leg_left_3_joint", "leg_right_3_joint"]]  # S_m: the sagittal DoFs (ankle, knee, hip) and their drives
  alpha: 876.0  # N m/rad: gravity Hessian norm of the sagittal model at q_d, feet fixed (eq. 4)
  rigid_kp: 600.0  # K_p, PD position gain of the other (rigid) joints [N m/rad]
  joint_armature: 0.05  # rotor inertia on every joint's link side [kg m^2]

# Contacts simulated by MuJoCo (simulation/dataset_writer.py, contacts_section): sole
# polygons in the foot link frame (m), friction of each pair (MuJoCo: the larger geom value).
contacts:
  foot_l: {polygon: [[0.120000, -0.060000, 0.120000], [0.120000, -0.060000, -0.090000], [0.120000, 0.080000, -0.090000], [0.120000, 0.080000, 0.120000]], friction: 1.0}
  foot_r: {polygon: [[0.120000, -0.080000, 0.120000], [0.120000, -0.080000, -0.090000], [0.120000, 0.060000, -0.090000], [0.120000, 0.060000, 0.120000]], friction: 1.0}
