"""The single-environment face, :class:`HexapodEnv`.

The class docstring is the environment's reference, as in Gymnasium's own envs:
spaces, rewards, episode end, arguments, version history (``help(HexapodEnv)``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from hexapod_gym import _common
from hexapod_gym._common import CoreFace, FaceArgs

__all__ = ["HexapodEnv"]


class HexapodEnv(CoreFace, gym.Env, EzPickle):
    r"""The hexapod of Liu et al. (2020) doing one task of the paper's walking plan.

    ## Description

    A small six-legged robot, the bionic hexapod of Liu et al. (2020),
    [*Motion Simulation of Bionic Hexapod Robot Based on ADAMS/MATLAB
    Co-simulation*](https://doi.org/10.1088/1742-6596/1601/6/062032) (J. Phys.:
    Conf. Ser. 1601 062032), simulated in Rust with rapier3d. Each leg has three
    revolute joints (alpha at the root, beta at the hip, gamma at the knee) driven
    by position servos. The paper's analytic tripod gait (compound cycloid, eq.
    5-7; half-wave-sine turning, eq. 8) runs underneath: in the default action
    mode the policy's action is a **residual** on the gait's joint targets, so a
    zero action *is* the paper's gait and every learned policy is measured
    against it.

    Legs are numbered 1-6 clockwise seen from above, starting right-front:
    1 RF, 2 RM, 3 RR, 4 LR, 5 LM, 6 LF; tripods {1, 3, 5} and {2, 4, 6}. World
    frame: z up, x along the straight road, y to the left; body frame: x forward.

    There are four tasks, the phases of the paper's walking plan (Table 2), and
    randomised variants of the first and of the whole plan:

    | Task | Id | Terrain | Goal | Duration |
    |---|---|---|---|---|
    | `straight` | `hexapod_gym/Straight-v2` | flat | walk 1200 mm along +x | 24 s |
    | `turn` | `hexapod_gym/Turn-v2` | flat | turn 90 deg left in place | 12 s |
    | `stairs` | `hexapod_gym/Stairs-v2` | 8 steps of 20 mm | climb 1600 mm of steps | 44 s |
    | `course` | `hexapod_gym/Course-v2` | the paper's course | all three phases in order | 80 s |
    | `straight_random` | `hexapod_gym/StraightRandom-v2` | sloped | walk at a set speed | 24 s |
    | `course_random` | `hexapod_gym/CourseRandom-v2` | drawn course | all three phases | 80 s |

    `straight_random` draws per episode the friction (x0.4-1.2), body mass
    (x0.8-1.5) and motor strength (x0.7-1.2), a slope of up to 0.1 rad rising
    in a random direction, a start heading up to 0.1 rad off the road's, and a
    forward-speed command of 0.5-2 x the gait's 47.5 mm/s; every 3 s the body
    is pushed (up to 0.4 m/s in a random horizontal direction and 2 rad/s of
    yaw rate). Its reward tracks the command instead of paying distance, its
    observation has the route offset and the tracked speed, and its actions
    modulate the gait (22 actions, below). The paper's gait, open loop,
    succeeds in 57 of 100 held-out episodes at its own speed; a scripted
    steering rule on the route offset in 98 (docs/RESULTS.md).

    `course_random` is `course` with its geometry drawn per episode: the road
    0.8-1.6 m long (the corner), the stairs rising 70-110 deg from +x (the turn's
    target heading and the climb's), 4-10 steps of 15-25 mm rise and 150-250 mm
    tread, starting 0.45 m from the corner, 0.8 m wide. The phases keep their
    times (24 + 12 + 44 s), the route and the headings follow the draw, its
    observation has the route offset and the tracked speed, and its actions
    modulate the gait (22 actions). Its command is paced by the drawn route
    (`task.command.paced_by_route`): in each walking phase, the route that phase
    walks over its duration (the corner's distance over 24 s; the landing's
    middle's over the 44 s climb; 0.6-1.5 x the gait's speed), so that a walk
    tracking it is at the corner when the turn begins and on the landing at the
    end; the reward tracks it instead of paying distance. The paper's gait,
    open loop, succeeds in 17 of 100 held-out episodes (seeds 10000-10099: it
    misses the corner, ends off heading, or walks off the flight's side).

    This class is the Rust vector core (:class:`hexapod_gym._core.VecCore`) with
    one environment: :class:`hexapod_gym.HexapodVectorEnv` and
    :class:`hexapod_gym.sb3.HexapodVecEnv` run the same code for N environments.

    ## Action Space

    `Box(-1, 1, (18,), float32)`: three joints per leg, legs 1-6, entry
    `3 * (leg - 1) + joint`; `(22,)` with gait modulation (below), whose four
    entries follow the 18. Values outside [-1, 1] are clipped, however far out,
    and counted: `info["action_clipped"]` is the number of clipped entries of that
    step's action (0 to 18, or 22). A non-finite value (NaN, inf, or a float64 beyond
    float32's range, which becomes inf) raises `ActionError` (a `ValueError`)
    naming the entry, and nothing moves; so does a wrong shape, naming the shape
    expected. Arrays of another real dtype, lists and
    non-contiguous arrays are converted once to float32 (an extra copy: pass
    float32 to avoid it). The mode is the config key `task.action.mode`.

    ### `joint_residual` (default)

    Joint target = the gait's target + `residual_scale_rad` (default 0.3 rad)
    x action, clamped to the joint limits.

    | Num | Leg | Joint | Min | Max | Unit |
    |---|---|---|---|---|---|
    | 0 | 1 RF | alpha | -1 | 1 | rad x residual_scale_rad |
    | 1 | 1 RF | beta | -1 | 1 | rad x residual_scale_rad |
    | 2 | 1 RF | gamma | -1 | 1 | rad x residual_scale_rad |
    | 3 | 2 RM | alpha | -1 | 1 | rad x residual_scale_rad |
    | 4 | 2 RM | beta | -1 | 1 | rad x residual_scale_rad |
    | 5 | 2 RM | gamma | -1 | 1 | rad x residual_scale_rad |
    | 6 | 3 RR | alpha | -1 | 1 | rad x residual_scale_rad |
    | 7 | 3 RR | beta | -1 | 1 | rad x residual_scale_rad |
    | 8 | 3 RR | gamma | -1 | 1 | rad x residual_scale_rad |
    | 9 | 4 LR | alpha | -1 | 1 | rad x residual_scale_rad |
    | 10 | 4 LR | beta | -1 | 1 | rad x residual_scale_rad |
    | 11 | 4 LR | gamma | -1 | 1 | rad x residual_scale_rad |
    | 12 | 5 LM | alpha | -1 | 1 | rad x residual_scale_rad |
    | 13 | 5 LM | beta | -1 | 1 | rad x residual_scale_rad |
    | 14 | 5 LM | gamma | -1 | 1 | rad x residual_scale_rad |
    | 15 | 6 LF | alpha | -1 | 1 | rad x residual_scale_rad |
    | 16 | 6 LF | beta | -1 | 1 | rad x residual_scale_rad |
    | 17 | 6 LF | gamma | -1 | 1 | rad x residual_scale_rad |

    ### `foot_residual`

    Foot target = the gait's foot position in the leg frame (x outward from the
    body's side, y along the walking direction, z up) + `foot_residual_scale_m`
    (default 0.03 m) x action, through the inverse kinematics (eq. 4).

    | Num | Leg | Joint | Min | Max | Unit |
    |---|---|---|---|---|---|
    | 0 | 1 RF | foot x (outward) | -1 | 1 | m x foot_residual_scale_m |
    | 1 | 1 RF | foot y (forward) | -1 | 1 | m x foot_residual_scale_m |
    | 2 | 1 RF | foot z (up) | -1 | 1 | m x foot_residual_scale_m |
    | 3 | 2 RM | foot x (outward) | -1 | 1 | m x foot_residual_scale_m |
    | 4 | 2 RM | foot y (forward) | -1 | 1 | m x foot_residual_scale_m |
    | 5 | 2 RM | foot z (up) | -1 | 1 | m x foot_residual_scale_m |
    | 6 | 3 RR | foot x (outward) | -1 | 1 | m x foot_residual_scale_m |
    | 7 | 3 RR | foot y (forward) | -1 | 1 | m x foot_residual_scale_m |
    | 8 | 3 RR | foot z (up) | -1 | 1 | m x foot_residual_scale_m |
    | 9 | 4 LR | foot x (outward) | -1 | 1 | m x foot_residual_scale_m |
    | 10 | 4 LR | foot y (forward) | -1 | 1 | m x foot_residual_scale_m |
    | 11 | 4 LR | foot z (up) | -1 | 1 | m x foot_residual_scale_m |
    | 12 | 5 LM | foot x (outward) | -1 | 1 | m x foot_residual_scale_m |
    | 13 | 5 LM | foot y (forward) | -1 | 1 | m x foot_residual_scale_m |
    | 14 | 5 LM | foot z (up) | -1 | 1 | m x foot_residual_scale_m |
    | 15 | 6 LF | foot x (outward) | -1 | 1 | m x foot_residual_scale_m |
    | 16 | 6 LF | foot y (forward) | -1 | 1 | m x foot_residual_scale_m |
    | 17 | 6 LF | foot z (up) | -1 | 1 | m x foot_residual_scale_m |

    ### `joint_absolute`

    No gait (the ablation that shows what the gait is worth): each action spans
    its joint's limits linearly, -1 at the lower and 1 at the upper limit.

    | Num | Leg | Joint | Min | Max | Unit |
    |---|---|---|---|---|---|
    | 0 | 1 RF | alpha | -1 = -1.3090 | 1 = 1.3090 | rad |
    | 1 | 1 RF | beta | -1 = -0.3491 | 1 = 1.3963 | rad |
    | 2 | 1 RF | gamma | -1 = -2.3562 | 1 = -0.0873 | rad |
    | 3 | 2 RM | alpha | -1 = -1.3090 | 1 = 1.3090 | rad |
    | 4 | 2 RM | beta | -1 = -0.3491 | 1 = 1.3963 | rad |
    | 5 | 2 RM | gamma | -1 = -2.3562 | 1 = -0.0873 | rad |
    | 6 | 3 RR | alpha | -1 = -1.3090 | 1 = 1.3090 | rad |
    | 7 | 3 RR | beta | -1 = -0.3491 | 1 = 1.3963 | rad |
    | 8 | 3 RR | gamma | -1 = -2.3562 | 1 = -0.0873 | rad |
    | 9 | 4 LR | alpha | -1 = -1.3090 | 1 = 1.3090 | rad |
    | 10 | 4 LR | beta | -1 = -0.3491 | 1 = 1.3963 | rad |
    | 11 | 4 LR | gamma | -1 = -2.3562 | 1 = -0.0873 | rad |
    | 12 | 5 LM | alpha | -1 = -1.3090 | 1 = 1.3090 | rad |
    | 13 | 5 LM | beta | -1 = -0.3491 | 1 = 1.3963 | rad |
    | 14 | 5 LM | gamma | -1 = -2.3562 | 1 = -0.0873 | rad |
    | 15 | 6 LF | alpha | -1 = -1.3090 | 1 = 1.3090 | rad |
    | 16 | 6 LF | beta | -1 = -0.3491 | 1 = 1.3963 | rad |
    | 17 | 6 LF | gamma | -1 = -2.3562 | 1 = -0.0873 | rad |

    ### Gait modulation (PMTG)

    With `task.action.modulation.enabled` (on in `straight_random` and
    `course_random`, off elsewhere; not with `joint_absolute`), four more actions change the
    analytic gait under either residual, as in Iscen et al.'s policies
    modulating trajectory generators (2018): walking faster or stepping higher
    is a change of the paper's gait, not a fight against it. Action 0 is the
    paper's value exactly, so a zero action is still the paper's gait to the
    bit; -1 and +1 are the bounds (`task.action.modulation.<name>`), linear on
    each side of 0:

    | Num | Name | Changes | Bounds (-1 .. 0 .. 1) |
    |---|---|---|---|
    | 18 | `stride` | stride S (95 mm) | x0.5 .. x1 .. x1.5 (`stride_scale`) |
    | 19 | `step_height` | lift H (25 mm), turn's B | x0.5 .. x1 .. x2 (`step_height_scale`) |
    | 20 | `period` | period T (4 s) | x0.5 .. x1 .. x2 (`period_scale`) |
    | 21 | `turn` | the turn k | -0.5 .. 0 .. 0.5 (`turn`) |

    The period's factor sets the rate of the gait's clock (1 / factor). The
    turn k gives the right legs a stride S (1 + k) and the left S (1 - k), so
    k > 0 steers left; in the turning gait it makes A into A (1 + k). The
    factors in use follow the action's through a first-order lag of
    `time_constant_s` (0.5 s; 0: at once), and are observed
    (`gait_modulation`): a new stride each 40 ms would move every foot's
    target at once, and exploration noise on the four actions alone then
    cost 70 times the gait's energy (docs/RESULTS.md). With
    `task.action.modulation.per_step` (off by default) the modulation is
    chosen per step: each tripod takes the stride, lift and turn in use when
    it lifts off and walks them until it next does (its swing and the stance
    after it), the clock alone staying live. A stride changed mid-stance
    drags the feet that carry the robot and one changed mid-swing jerks the
    leg: noise on the stride, lift and turn costs 3.3 times the gait's
    energy live and 1.05 times per step (env-core/tests/modulation.rs).
    With `task.command.paces_gait` (off by default) the command paces the
    clock: in a walking phase with a command it runs at the command over the
    gait's own speed (within the period factor's reach), so the zero action
    walks the command on level ground with the paper's stride, and the
    period's factor scales that paced clock. A period changes when the feet
    move, not where: of the gait's parameters it costs the servos least.

    The gait's clock restarts with each phase of the walking plan, whose
    phases still end on the episode's time. A phase that ends modulated can
    end mid-stride; the next one starts from that pose, as the paper's turn
    starts from the walk's (each leg holds until its first swing and blends
    in during it), not with a jump to its own start pose (which drove the
    joints at the servos' 6 rad/s). Held for 12 s from the start,
    stride +1 walks 1.39 times the paper's distance, period -1 1.96 times,
    period +1 0.50 times, and turn +1 and -1 yaw 65 and 64 deg
    (env-core/tests/modulation.rs).

    ## Observation Space

    `Box(-inf, inf, (74,), float32)` (76 with the route offset, 86 with the height
    scan, 88 with both; 8 more with gait modulation, 1 more each with the tracked
    speed and the time left in the phase), in groups whose names and slices are
    exported: `env.unwrapped.obs_names` (one name per entry) and
    `env.unwrapped.obs_slices` (`{group: slice}`).

    | Group | Entries | Unit | Description |
    |---|---|---|---|
    | `gait_phase` | 2 | - | sin and cos of the gait cycle's phase |
    | `projected_gravity` | 3 | - | unit gravity vector in the body frame |
    | `linear_velocity` | 3 | m/s | body linear velocity, body frame |
    | `angular_velocity` | 3 | rad/s | body angular velocity, body frame |
    | `height` | 1 | m | body centre above the terrain under it |
    | `joint_angles` | 18 | rad | joint angles, leg frame (the paper's alpha, beta, gamma) |
    | `joint_velocities` | 18 | rad/s | joint angular velocities |
    | `previous_action` | 18 | - | the previous step's action, clipped to [-1, 1] |
    | `foot_contacts` | 6 | - | 1 where the foot's normal force exceeds 0.1 N, else 0 |
    | `command` | 2 | m/s, rad | the speed command (else the gait's); target minus current heading |
    | `route_offset` | 2 | m | excluded by default (`include_route_offset_in_observation=True`): |
    | | | | the route's nearest point, m ahead of and left of the body centre (heading frame) |
    | `height_scan` | 12 | m | excluded by default (`include_height_scan_in_observation=True`): |
    | | | | body centre height minus the terrain's at `scan_forward_m` x `scan_lateral_m` points |

    Noise (Gaussian, std; all 0 by default): `joint_angle_noise_rad`,
    `joint_velocity_noise_rad_s`, `angular_velocity_noise_rad_s`, `gravity_noise`.

    The Box is unbounded because velocities, angles and heights have no physical
    bounds to state (as in Gymnasium's MuJoCo environments), so
    `gymnasium.utils.env_checker.check_env` warns twice, intentionally: "A Box
    observation space minimum value is -infinity" and "... maximum value is
    infinity". SB3's `check_env` does not warn.

    | Num | Name | Group | Unit |
    |---|---|---|---|
    | 0 | `gait_phase_sin` | gait_phase | - |
    | 1 | `gait_phase_cos` | gait_phase | - |
    | 2 | `projected_gravity_x` | projected_gravity | - |
    | 3 | `projected_gravity_y` | projected_gravity | - |
    | 4 | `projected_gravity_z` | projected_gravity | - |
    | 5 | `linear_velocity_x` | linear_velocity | m/s |
    | 6 | `linear_velocity_y` | linear_velocity | m/s |
    | 7 | `linear_velocity_z` | linear_velocity | m/s |
    | 8 | `angular_velocity_x` | angular_velocity | rad/s |
    | 9 | `angular_velocity_y` | angular_velocity | rad/s |
    | 10 | `angular_velocity_z` | angular_velocity | rad/s |
    | 11 | `height` | height | m |
    | 12 | `joint_angle_leg1_alpha` | joint_angles | rad |
    | 13 | `joint_angle_leg1_beta` | joint_angles | rad |
    | 14 | `joint_angle_leg1_gamma` | joint_angles | rad |
    | 15 | `joint_angle_leg2_alpha` | joint_angles | rad |
    | 16 | `joint_angle_leg2_beta` | joint_angles | rad |
    | 17 | `joint_angle_leg2_gamma` | joint_angles | rad |
    | 18 | `joint_angle_leg3_alpha` | joint_angles | rad |
    | 19 | `joint_angle_leg3_beta` | joint_angles | rad |
    | 20 | `joint_angle_leg3_gamma` | joint_angles | rad |
    | 21 | `joint_angle_leg4_alpha` | joint_angles | rad |
    | 22 | `joint_angle_leg4_beta` | joint_angles | rad |
    | 23 | `joint_angle_leg4_gamma` | joint_angles | rad |
    | 24 | `joint_angle_leg5_alpha` | joint_angles | rad |
    | 25 | `joint_angle_leg5_beta` | joint_angles | rad |
    | 26 | `joint_angle_leg5_gamma` | joint_angles | rad |
    | 27 | `joint_angle_leg6_alpha` | joint_angles | rad |
    | 28 | `joint_angle_leg6_beta` | joint_angles | rad |
    | 29 | `joint_angle_leg6_gamma` | joint_angles | rad |
    | 30 | `joint_velocity_leg1_alpha` | joint_velocities | rad/s |
    | 31 | `joint_velocity_leg1_beta` | joint_velocities | rad/s |
    | 32 | `joint_velocity_leg1_gamma` | joint_velocities | rad/s |
    | 33 | `joint_velocity_leg2_alpha` | joint_velocities | rad/s |
    | 34 | `joint_velocity_leg2_beta` | joint_velocities | rad/s |
    | 35 | `joint_velocity_leg2_gamma` | joint_velocities | rad/s |
    | 36 | `joint_velocity_leg3_alpha` | joint_velocities | rad/s |
    | 37 | `joint_velocity_leg3_beta` | joint_velocities | rad/s |
    | 38 | `joint_velocity_leg3_gamma` | joint_velocities | rad/s |
    | 39 | `joint_velocity_leg4_alpha` | joint_velocities | rad/s |
    | 40 | `joint_velocity_leg4_beta` | joint_velocities | rad/s |
    | 41 | `joint_velocity_leg4_gamma` | joint_velocities | rad/s |
    | 42 | `joint_velocity_leg5_alpha` | joint_velocities | rad/s |
    | 43 | `joint_velocity_leg5_beta` | joint_velocities | rad/s |
    | 44 | `joint_velocity_leg5_gamma` | joint_velocities | rad/s |
    | 45 | `joint_velocity_leg6_alpha` | joint_velocities | rad/s |
    | 46 | `joint_velocity_leg6_beta` | joint_velocities | rad/s |
    | 47 | `joint_velocity_leg6_gamma` | joint_velocities | rad/s |
    | 48 | `previous_action_leg1_alpha` | previous_action | - |
    | 49 | `previous_action_leg1_beta` | previous_action | - |
    | 50 | `previous_action_leg1_gamma` | previous_action | - |
    | 51 | `previous_action_leg2_alpha` | previous_action | - |
    | 52 | `previous_action_leg2_beta` | previous_action | - |
    | 53 | `previous_action_leg2_gamma` | previous_action | - |
    | 54 | `previous_action_leg3_alpha` | previous_action | - |
    | 55 | `previous_action_leg3_beta` | previous_action | - |
    | 56 | `previous_action_leg3_gamma` | previous_action | - |
    | 57 | `previous_action_leg4_alpha` | previous_action | - |
    | 58 | `previous_action_leg4_beta` | previous_action | - |
    | 59 | `previous_action_leg4_gamma` | previous_action | - |
    | 60 | `previous_action_leg5_alpha` | previous_action | - |
    | 61 | `previous_action_leg5_beta` | previous_action | - |
    | 62 | `previous_action_leg5_gamma` | previous_action | - |
    | 63 | `previous_action_leg6_alpha` | previous_action | - |
    | 64 | `previous_action_leg6_beta` | previous_action | - |
    | 65 | `previous_action_leg6_gamma` | previous_action | - |
    | 66 | `foot_contact_leg1` | foot_contacts | - |
    | 67 | `foot_contact_leg2` | foot_contacts | - |
    | 68 | `foot_contact_leg3` | foot_contacts | - |
    | 69 | `foot_contact_leg4` | foot_contacts | - |
    | 70 | `foot_contact_leg5` | foot_contacts | - |
    | 71 | `foot_contact_leg6` | foot_contacts | - |
    | 72 | `command_forward_speed` | command | m/s |
    | 73 | `command_heading_error` | command | rad |
    | 74.. | `route_offset_forward`, `route_offset_left` | route_offset | m (excluded by default) |
    | 74.. | `height_scan_<k>` | height_scan | m (excluded by default; 76.. after route_offset) |

    With gait modulation, `previous_action` has 22 entries (48-69; the last four
    `previous_action_stride`, `_step_height`, `_period` and `_turn`), every
    later entry moves up by 4, and the group `gait_modulation` comes last: the
    factors in use, `gait_modulation_stride`, `_step_height`, `_period` (x the
    paper's S, H, T) and `_turn` (k). With `task.observation.tracked_speed`
    (on in `straight_random` and `course_random`), the group `tracked_speed`
    follows, last: the `speed` metric in m/s, route progress over the last gait
    period, which the speed reward compares with the command (a robot's odometry
    knows it; the policy cannot work it out from one step's state, for the
    body's speed swings within each stance). With
    `task.observation.phase_time_left` (on in `course_random`), the group
    `phase_time_left` comes after it, last: the time in s until the walking
    plan's current phase ends (the last phase ends with the episode), on the
    episode's clock. The plan is on the clock, so how much of a turn or a climb
    is left is part of the task's state; in `course_random` it is what paces
    the turn (the turning gait turns at least half its rate at any action).

    ## Physics

    What a policy can make the robot do is what the real one could:

    - **Servos** follow a DC motor's torque-speed line: the stall torque
      (`robot.servo.torque_limit_nm`, 2 N m) at rest, falling linearly to zero at
      the no-load speed (`speed_limit_rad_s`, 6 rad/s). Their controller is a PD
      law (`stiffness_nm_per_rad`, `damping_nms_per_rad`) whose drive saturates
      at the stall torque; beyond the no-load speed (a load can overhaul a
      motor) it brakes, reaching the stall torque at 1.1 times that speed, and
      no joint turns faster than that (`servo.overspeed_margin`): what a contact
      impulse adds beyond it within a step (a leg slammed into the ground) is
      taken out along the joint, as a gearbox would, the body taking the
      reaction. Under bang-bang actions on `stairs` no joint exceeds 1.1 times
      the no-load speed (v0: 25 % of joint-steps did, at up to 3.1 times). The
      torque in the energy term is the one the simulation applies.
      `configs/robot.toml` gives the sources.
    - **Collisions**: the body (a box), every leg link (coxa, femur and tibia,
      capsules of radius `links.collision_radius_m`, 6 mm, drawn as rendered) and
      the feet (8 mm balls) collide with the terrain; a shin cannot pass through a
      riser. The robot does not collide with itself. Only the feet's forces are
      `info["foot_forces"]` and the foot-contact observation; only the body's
      contact ends an episode.

    ## Rewards

    The reward of a step is the sum of twelve weighted terms; each is reported as
    `info["reward_<term>"]` (already weighted, with its sign). The weight w of term
    `<term>` is the config key `task.reward.<term>`, also set by the keyword
    `reward_weights` (`HexapodEnv(task="stairs", reward_weights={"energy": 0.01})`).
    dt is the control period (0.04 s), a the action, a' the previous action, v the
    tracked speed (route progress per s over the last `command.speed_window_s`, 4 s,
    of the gait's clock: one gait period at any period factor, for the body's speed
    swings within each stance) and c the command; defaults per
    task:

    | Term | Per step | straight | turn | stairs | course | straight_random | course_random |
    |---|---|---|---|---|---|---|---|
    | `progress` | w x (metres gained along the route) | 10 | 0 | 10 | 10 | 0 | 0 |
    | `speed` | w x exp(-((v - c) / (0.25 c))^2) x dt (walking, commanded) | 0 | 0 | 0 | 0 | 1 | 1 |
    | `lateral` | -w x (distance from the route, m) x dt | 1 | 5 | 1 | 1 | 1 | 1 |
    | `heading` | w x (heading error removed, rad) | 1 | 5 | 1 | 5 | 1 | 5 |
    | `height` | w x (terrain height gained under the body, m) | 0 | 0 | 20 | 20 | 0 | 20 |
    | `attitude` | -w x (roll^2 + pitch^2) x dt | 1 | 1 | 1 | 1 | 1 | 1 |
    | `energy` | -w x sum abs(torque speed) dt (J) | 0.005 | 0.005 | 0.005 | 0.005 | 0.005 | 0.005 |
    | `action` | -w x mean(a^2) x dt | 0.05 | 0.05 | 0.05 | 0.05 | 0.05 | 0.05 |
    | `action_rate` | -w x mean((a - a')^2) x dt | 0.05 | 0.05 | 0.05 | 0.05 | 0.05 | 0.05 |
    | `on_course` | w x dt within success's bounds of route and heading | 0 | 0 | 0 | 0 | 1 | 0 |
    | `alive` | w x dt | 0 | 0 | 0 | 0 | 0 | 0 |
    | `success` | w once, on the step an episode ends as a success | 0 | 0 | 0 | 0 | 0 | 0 |
    | `termination` | -w on the step of a fall or body contact | 60 | 30 | 110 | 300 | 60 | 300 |

    The termination penalty is more than twice the worst rest of an episode
    measured under flailing actions that fall and go on (9, 10, 40 and 80;
    env-core/tests/credibility.rs), so that ending an episode early never pays.
    A fall is also charged the costs it stops: the per-second terms' costs so far
    per s (their gains left out) times the time left to `duration_s`, so that no
    training config's weights make a fall pay (env-core/tests/economics.rs). With
    `task.reward.fall_pace_floor_m` > 0 (0, off, everywhere) that pace is at least
    `lateral` x this per s: a fall at an episode's start, whose pace has seen nothing,
    then costs what a walk that far off the road would pay for the time left.

    `success` pays once, on the step an episode ends as a success (the stairs'
    second on the top; the other tasks' last step). Progress and height pay a near
    miss almost all that a climb earns, so without it a walk that times out a tread
    short on the road's centre can out-earn a climb that wanders within success's
    bounds (`configs/train/stairs_hard_modulated.toml` sets it).

    `on_course` pays each second within `task.success.max_deviation_m` of the
    route and `heading_tolerance_rad` of the phase's heading: on straight_random
    the bounds its success judges at the end (6 cm, 10 deg). A turn's heading
    error is to its final heading, so a turning phase earns little of it.
    `lateral` and `heading` charge a drift in proportion,
    so a walk ending 8 cm off the road (a failure) cost little more than one
    5 cm off; on `straight_random` with the gait's clock paced by the command,
    the gait out-earned a policy that succeeded twice as often until this term.

    With `task.reward.heading_lookahead_m` > 0 (0, off, in every built-in task), the
    `heading` term of a walking phase removes the heading error plus the bearing
    of the road that far ahead, atan(route offset to the left / lookahead): a
    walk pushed off the road is paid for turning back to it, as a steering rule
    would be, not only for turning parallel to it. Success still judges the
    heading itself.

    The `speed` kernel's width is `task.command.speed_tolerance` (0.25 of the
    command); `task.command.speed_kernel = "laplacian"` (default `"gaussian"`)
    pays exp(-|v - c| / (w c)) instead: the Gaussian is flat at its peak (0.85 of
    its most at a 10 % error), the Laplacian as steep there as anywhere, so each
    last percent of error costs. `task.command.speed_precision` > 0 (default 0)
    pays half the kernel and half a narrow Gaussian of that width: at 0.07, 0.60
    of the most at a 5 % error and 0.13 at 10 %, straight_random's success bar.

    With `task.reward.energy_reference_speed_m_s` > 0 (0, off, in every built-in
    task), a commanded walk's `energy` term charges each J times that speed over
    the command: the same per metre at any command, as the cost of transport
    (J/m) is judged, so that a fast command is not walked slowly to save energy.

    `info` also carries the body pose, `x_position`, `y_position`, `z_position`
    (m, world frame), `roll`, `pitch` and `yaw` (rad; yaw is the heading,
    unwrapped, so a full turn reads 2 pi), the task metrics `distance` (m along the
    route), `deviation` (m from it), `height_gained` (m), `energy` (J this
    episode), `phase` (index of the walking-plan phase), `success` (1.0 while
    the task's success condition holds, see Episode End; a fall clears it),
    `command_speed` (m/s; 0 without a command), `speed` (v above, m/s) and
    `speed_error` (RMS of (v - c) / c over the walking steps after the first
    window, so far: at the episode's end, its speed-tracking error),
    `difficulty` (the curriculum's level the episode was drawn at, 1 by default:
    see `set_difficulty`), `start_time` (s: the plan time the episode started at,
    0 unless `start.along_plan`, see Starting State), `physics_error` (bool),
    `action_clipped` (int: entries of the action outside [-1, 1], clipped) and
    `foot_forces` (float32 array of 6: each foot's normal force in N, legs 1-6).
    The step that ends an episode adds `is_success` (bool: `success` at that
    step, as SB3's `Monitor` and `EvalCallback` read it). A reset's `info` has the pose and the
    metrics.

    ## Starting State

    The robot stands at the world origin facing +x on its terrain, in the gait's
    initial pose, at rest, with reset noise: `reset.joint_noise_rad` (default
    0.03 rad) of uniform noise on every starting joint angle and
    `reset.yaw_noise_rad` (0.03 rad) on the heading, so different seeds give
    different episodes, as Gymnasium's MuJoCo envs do with `reset_noise_scale`.
    The paper's experiment sets both to 0 (`reset_noise_scale=0.0`;
    baselines/evaluate/gait.py does). The
    `randomization.*_scale` ranges draw friction, body-mass and servo-strength
    scales per episode, `randomization.slope_rad` a slope (gravity tilted by up
    to that angle away from a random uphill direction; the observed gravity is
    the tilted one), `randomization.push_*` pushes during the episode, and
    `randomization.physics_dt_s` a physics step per episode from a list (for
    example `[0.005, 0.01, 0.02]`, each dividing the 40 ms control period: the
    control period, `dt` and the episode's length in steps stay), and
    `randomization.action_latency_s` a servo latency per episode from a range
    (for example `[0.0, 0.02]`, rounded to whole physics steps, at most the
    control period: for that long each action's joint residual waits and the
    previous one drives the servos; all off by default);
    `command.forward_speed_m_s` draws the speed command.
    `reset(seed=...)` seeds the environment's random numbers (in Rust) for
    reproducible noise.

    With `start.along_plan` (off by default; for training: DeepMimic's reference
    state initialisation), an episode instead starts at a plan time t0 drawn per
    episode, uniformly over the plan or by `start.phase_weights` (one per phase),
    on the control grid: the robot on the episode's route where the plan has it
    at t0 (a walk at its command, else the gait's speed; a turn at its corner,
    the heading linear in time), at the plan's heading, its joints at the gait's
    targets (both with the reset noise), lowered until a collider touches the
    terrain and settled for `start.settle_s` (0.3 s) with the joints held. The
    gait's clock reads t0 (with `task.command.paces_gait`, where the paced walk
    from t = 0 has it, each phase's hand-over to the next included); the phases,
    the command, success and truncation at `duration_s` run on from there
    (`info["start_time"]` is t0). Evaluation (baselines/evaluate/policy.py,
    baselines.train.ppo's periodic evaluation) always starts at t = 0.

    ## Episode End

    ### Termination

    The episode terminates when the robot falls, with the termination penalty:
    the body centre is less than `termination.min_height_m` (0.04 m) above the
    terrain, or the body tilts more than `termination.max_tilt_rad` (0.8 rad)
    from upright, or (with `termination.body_contact`, default true) the body
    touches the terrain. A fall is never a success.

    It also terminates, without a penalty, when a task with `success.hold_s`
    above 0 has held its success condition that long: `stairs` ends 1 s after
    the robot stands on the top step (within `success.max_deviation_m` of the
    route), so it does not walk off the far end.

    ### Success

    Success describes the end of the episode, not one moment on the way
    (`info["success"]` at the last step, `info["is_success"]`):

    - `straight`: at the end, at least `success.distance_m` (1.08 m) along the
      route, within `max_deviation_m` (0.06 m) of it and within
      `heading_tolerance_rad` (10 deg) of the heading;
    - `straight` with a speed command (`straight_random`): instead of the
      distance, the speed tracked, an RMS error (`speed_error`) of at most
      `success.max_speed_error` (10 %) of the command, on the route and the heading;
    - `turn`: at the end, within 10 deg of the target heading (90 deg left) and
      within 0.06 m of the start;
    - `stairs`: standing on the top, within 0.2 m of the route, for 1 s;
    - `course` and `course_random`: at the end, standing on the top of the
      stairs, within 0.2 m of the route (`course_random`: the episode's drawn
      stairs and route).

    ### Truncation

    After `duration_s` of simulated time: 24, 12, 44 and 80 s (600, 300, 1100 and
    2000 steps of 0.04 s; `straight_random` 24 s, `course_random` 80 s).
    The registered ids set `max_episode_steps` to the same number; when you
    shorten or lengthen `duration_s` through `gymnasium.make`, pass
    `max_episode_steps` too (the shorter of the two ends the episode).

    A physics fault truncates the episode too (the simulator failed, not the
    robot: no terminal state, no penalty, no success), with
    `info["physics_error"]` true: a non-finite state, or a finite one no motion
    of this robot reaches (each bound a few times its maxima: body faster than
    5 m/s, turning faster than 30 rad/s, a joint faster than 30 rad/s, or 100 m
    from the origin), or a step whose observation or reward is not finite. That
    step returns the last sound observation, reward 0 (every `reward_<term>` 0)
    and, in `info`, the last sound pose, foot forces and metrics; the next reset
    rebuilds the world from its template.
    `physics_error_count` counts the faults. Configurations known to blow up are
    rejected when the env is made instead (links under 1 g or thinner than 1 mm, a
    body under 10 g, a `dt_s` out of its range; docs/RELIABILITY.md lists what was
    tried). A Rust panic inside the simulation raises `EnvPanicError` (a
    `RuntimeError`) naming the environment; the environment has already been
    reset, so `reset()` and carry on (`panic_count` counts them).

    ## Arguments

    ```python
    import gymnasium as gym
    import hexapod_gym  # registers the ids

    env = gym.make("hexapod_gym/Stairs-v2", duration_s=10.0, max_episode_steps=250,
                   action_mode="foot_residual", reward_weights={"lateral": 2.0},
                   **{"task.terrain.step_rise_m": 0.03})
    env = hexapod_gym.HexapodEnv(task="my_task.toml", reset_noise_scale=0.0)
    ```

    | Parameter | Type | Default | Description |
    |---|---|---|---|
    | `task` | str | `"straight"` | a task name (`hexapod_gym.TASKS`) or a `.toml` task file |
    | `render_mode` | str or None | `None` | `"rgb_array"` (frames), `"human"` (a page): Rendering |
    | `width` | int | `640` | image width in pixels, in [1, 8192] |
    | `height` | int | `480` | image height in pixels, in [1, 8192] |
    | `camera_config` | dict or None | `None` | camera settings (keys below); None: the defaults |
    | `human_port` | int or None | `None` | the human mode's port on 127.0.0.1; None: a free one |
    | `**overrides` | bool, int, float, str, list, dict | - | any config key by its full path |

    The common knobs are keywords too, named as Gymnasium's MuJoCo environments
    name theirs; each sets the config keys shown, and None (the default) keeps
    the task file's value:

    | Keyword | Type | Sets |
    |---|---|---|
    | `duration_s` | float | `task.duration_s`: simulated seconds per episode |
    | `action_mode` | str | `task.action.mode` (see Action Space) |
    | `reset_noise_scale` | float | `task.reset.joint_noise_rad` and `task.reset.yaw_noise_rad` |
    | `reward_weights` | dict | `task.reward.<term>` for each `{term: weight}` given |
    | `include_height_scan_in_observation` | bool | `task.observation.height_scan` |
    | `include_route_offset_in_observation` | bool | `task.observation.route_offset` |

    Every other value of the configuration is set by its full dotted path, with
    `**{...}` since a path is not a Python name: `"task.terrain.step_rise_m"`,
    `"robot.servo.stiffness_nm_per_rad"`. `Config(task).override_keys()` lists
    the paths, with units in their names (`configs/robot.toml` and
    `configs/tasks/*.toml` document each); `hexapod_gym._core.SHORTHANDS` maps
    each knob to its paths. A bare field name is not a key: `step_rise_m=0.03`
    raises `UnknownKeyError` naming `"task.terrain.step_rise_m"`, and a name
    that occurs in two places names both (`height` is the image's height; the
    height reward's weight is `reward_weights={"height": ...}`). An unknown key
    raises `UnknownKeyError` (a `TypeError`) listing the valid keys (and the
    nearest one, for a typo); a leaf set twice (by `reset_noise_scale` and
    `"task.reset.yaw_noise_rad"`), a wrong type or a value out of range raises
    `ValueError` naming the field.

    ### Rendering

    With `render_mode="rgb_array"`, `render()` returns the current state as a
    fresh uint8 array `[height, width, 3]`, drawn in Rust by a small z-buffered
    software rasteriser: no GPU, display or OpenGL, about 7 ms at 640 x 480 on
    one core. It shows the terrain (0.1 m checker, the steps), the body, the 18
    links (tripod {1, 3, 5} blue, {2, 4, 6} teal), the feet and the robot's
    shadow, from a camera that follows the body centre (which lands on the
    image's centre) along a direction fixed in the world, so turns are seen as
    turns. `metadata["render_fps"]` is `1 / dt` rounded to an integer (25 at the
    default 0.04 s), the rate of one frame per step; `RecordVideo` uses it.
    Rendering off costs nothing: no renderer exists and `step` never draws.
    After the step that ends an episode `render()` shows its last state (the
    fall, if it fell) until `reset()`.

    With `render_mode="human"` there is no window (it would need a display): the
    first `render()`, which `reset()` and `step()` call in this mode as Gymnasium's
    own environments do, serves a page on 127.0.0.1 (a free port, or `human_port`)
    and prints its address once, `hexapod_gym: watch it at http://127.0.0.1:<port>/`.
    Each `reset` and `step` then shows its frame on every open page, paced to
    `render_fps` frames per second of wall time (the episode plays in real time);
    drag on the picture to orbit the camera, scroll to zoom. With no page open
    nothing is drawn and nothing waits: a step costs under 5 % more than without
    rendering (docs/BENCHMARKS.md). `render()` returns None; `close()` stops the
    server. It needs the `viewer` extra (Bokeh serves the page and its own
    scripts: nothing comes from the network). `python -m hexapod_gym.view` plays
    a whole episode with its plots instead (see its module docs).

    `camera_config` keys (any missing one keeps its default); an unknown key
    raises `TypeError` naming it, a value out of range `ValueError` naming it:

    - `distance_m`: from the camera to the body centre, m, in [0.1, 50] (default 1.0);
    - `azimuth_rad`: heading of the view, counter-clockwise from world +x, finite
      (default 0.785: from behind and to the right of the start);
    - `elevation_rad`: how far the view looks down, in [-1.5, 1.5] (default 0.524);
    - `vertical_fov_rad`: vertical field of view, in [0.1, 3.0] (default 0.785).

    ```python
    env = gym.make("hexapod_gym/Course-v2", render_mode="rgb_array", width=320, height=240,
                   camera_config={"distance_m": 1.5, "azimuth_rad": 1.57})
    env = gym.wrappers.RecordVideo(env, "videos")  # needs the video extra (moviepy)
    ```

    ## Saved states

    `get_state()` returns the whole state of the environment as `bytes`, and
    `set_state(state)` (or `reset(options={"state": state})`) puts an
    environment of the same configuration in it, in this process or another:
    from there the same actions give the same observations, rewards,
    terminations, truncations and infos, bit for bit (planning from snapshots,
    replaying a failure from the step where it began, start-state curricula;
    `baselines/evaluate/plan_mpc.py` plans on the stairs this way).

    A state holds everything the next step reads: the rapier world (bodies,
    colliders, the multibody's joints, contacts with their solver warm starts,
    islands, broad phase), the episode's drawn terrain and randomisation
    (friction, mass, motor strength, slope, command), the servos' set-points and
    modes, the gait's clock and phase and the modulation's lag, the previous
    action, the random generator (so the next push and the next episode's draws),
    the task's tracker (route, the episode's start along it, speed window, metrics,
    energy, success hold), the episode's time and step count, and whether a restart
    is pending. It does not hold the configuration (its hash is checked instead),
    the renderer's camera, the fault counters (`physics_error_count`,
    `panic_count`), or any wrapper's state (`TimeLimit`,
    `RecordEpisodeStatistics`...). A state is about 70 KB
    and stays valid for the package version that wrote it.

    A state from another configuration, another state format or package
    version, or truncated or corrupted bytes (a checksum covers them) raises
    `StateError` (a `ValueError`) saying which, e.g. "state was saved under a
    different config (hash ...), this env's is ..."; the environment is then
    unchanged.

    ### Copies and pickling

    `pickle`, `copy.copy` and `copy.deepcopy` give an environment at the same
    state (its constructor arguments, through Gymnasium's `EzPickle`, then its
    saved state): in the same process or another, the copy continues as the
    original does. A closed environment pickles its arguments only (a new
    environment at its first state). The Rust objects underneath (`VecCore`,
    `Renderer`) refuse to be pickled or copied with a `TypeError` saying so;
    `Config` pickles as its full TOML text.

    ## Version History

    Each version's changes in full are in CHANGELOG.md ("Semantic modifications").

    * v2 (package 0.3.0): reward and success agree. `straight`'s road ends at its
      1.2 m goal (a sprint past it fails and earns less than the gait); a fall costs
      `reward_termination` plus the costs it stops; the observed body velocity is the
      state the next step starts from; the speed cap's torque is charged as work;
      `straight_random` pays each second on course (`on_course`, what success judges). A
      terrain curriculum (`[curriculum]`, `set_difficulty`, `info["difficulty"]`).
      Saved states (`get_state`, `set_state`, `reset(options={"state": ...})`);
      `pickle` and `copy.deepcopy` give an environment at the same state.
    * v1 (package 0.2): the servos' torque-speed line, every leg link colliding, a
      fall's penalty, success at the episode's end, reset noise; then the randomised
      tasks, gait modulation, speed commands, the course's drawn layouts, explicit
      keyword arguments.
    * v0 (package 0.1): the four tasks of Table 2, three action modes, the named
      observation layout and reward terms, the Rust vector core, `rgb_array`.

    Args:
        task: a task name (``"straight"``, ``"turn"``, ``"stairs"``, ``"course"``,
            ``"straight_random"``, ``"course_random"``), or the path of a
            task file (``.toml``, read at run time; see ``configs/tasks/base.toml``).
        render_mode: ``None`` (no rendering), ``"rgb_array"`` (``render()`` returns frames)
            or ``"human"`` (a live page on 127.0.0.1; see Rendering above).
        width: image width in pixels (``render_mode="rgb_array"``).
        height: image height in pixels (the height reward weight is ``task.reward.height``).
        camera_config: camera settings: ``distance_m``, ``azimuth_rad``, ``elevation_rad``,
            ``vertical_fov_rad`` (see Rendering above).
        human_port: the human mode's TCP port on 127.0.0.1; None picks a free one.
        duration_s: simulated seconds per episode (``task.duration_s``); None: the task's.
        action_mode: ``"joint_residual"``, ``"foot_residual"`` or ``"joint_absolute"``.
        reset_noise_scale: rad of uniform noise on the starting joints and yaw.
        reward_weights: ``{term: weight}`` for some reward terms; the rest keep the task's.
        include_height_scan_in_observation: append the ``height_scan`` group.
        include_route_offset_in_observation: append the ``route_offset`` group.
        **overrides: any other config value, by its full dotted path.

    Raises:
        ConfigError: unknown task, a value of the wrong type or out of range (a ValueError).
        UnknownKeyError: an override key that is not a config key (a bare field name
            included: the message names its full path), or a camera key that is not a
            camera setting (a TypeError).
        ValueError: an unsupported render mode.
        gymnasium.error.DependencyNotInstalled: ``render_mode="human"`` without the
            ``viewer`` extra (Bokeh, Pillow).
    """

    metadata: dict[str, Any] = {  # noqa: RUF012
        "render_modes": list(_common.RENDER_MODES),
        "render_fps": 25,
    }

    def __init__(
        self,
        task: str = "straight",
        *,
        render_mode: str | None = None,
        width: int = _common.DEFAULT_WIDTH,
        height: int = _common.DEFAULT_HEIGHT,
        camera_config: dict[str, Any] | None = None,
        human_port: int | None = None,
        duration_s: float | None = None,
        action_mode: str | None = None,
        reset_noise_scale: float | None = None,
        reward_weights: Mapping[str, float] | None = None,
        include_height_scan_in_observation: bool | None = None,
        include_route_offset_in_observation: bool | None = None,
        **overrides: Any,
    ):
        # NextStep: an ended episode keeps its last state (render() shows the fall)
        # until reset(), which draws the next start as a SameStep autoreset would:
        # the random stream, so the episodes, match the vector envs'.
        self._open(FaceArgs.of_call(locals(), num_threads=1, seed=0, autoreset_mode="NextStep"))
        self.action_space = _common.action_space(self._config)
        self.observation_space = _common.observation_space(self._config)
        self.metadata = {
            **type(self).metadata,
            "render_modes": list(_common.RENDER_MODES),
            "render_fps": _common.render_fps(self._config),
        }
        self._seeded = False
        self._last_reward = 0.0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Starts a new episode; ``seed`` reseeds the environment's random numbers.

        ``options={"state": state}`` puts the environment in a saved state
        instead (bytes from :meth:`get_state`, see Saved states above) and returns
        its observation and info (pose and metrics); no seed is taken with it
        (the state holds the random generator). No other option is supported.

        Raises:
            TypeError: ``seed`` is not None or an int; a state that is not bytes.
            ValueError: ``seed`` is outside [0, 2**64), an unknown option, or a seed
                with a state.
            StateError: a refused state (a ValueError; the environment is unchanged).
        """
        _common.check_seed(seed)
        _common.check_no_options(options, supported=("state",))
        if options is not None and "state" in options:
            if seed is not None:
                raise ValueError(
                    "reset(seed=..., options={'state': ...}): the state holds the random "
                    "generator; give one or the other"
                )
            self.set_state(options["state"])
            core = self._live_core()
            if self.render_mode == "human":
                self.render()
            return core.observations()[0], core.start_info_rows()[0]
        super().reset(seed=seed)
        core = self._live_core()
        if seed is not None:
            obs = core.reset(seed)
        elif not self._seeded:
            obs = core.reset(int(self.np_random.integers(2**63)))
        else:
            obs = core.reset(None)
        self._seeded = True
        if self.render_mode == "human":
            self.render()
        return obs[0], core.start_info_rows()[0]

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Advances one control step (``dt`` s) with ``action`` (18 numbers in [-1, 1], or 22).

        Raises:
            ActionError: wrong shape, or a non-finite entry (a ValueError; the env is
                unchanged).
            TypeError: values that are not real numbers.
            EnvPanicError: a Rust panic inside the simulation (a RuntimeError); the
                environment was reset to a new episode.
        """
        core = self._live_core()
        dim = self._config.action_dim
        actions = _common.as_actions(action, (dim,)).reshape(1, dim)
        batch = core.step(actions)
        terminated = bool(batch.terminated[0])
        truncated = bool(batch.truncated[0])
        info = batch.info_rows()[0]
        if terminated or truncated:
            info["is_success"] = bool(batch.is_success[0])
        reward = float(batch.rewards[0])
        if self.render_mode == "human":
            self._last_reward = reward
            self.render()
        return batch.obs[0], reward, terminated, truncated, info

    def get_state(self) -> bytes:
        """The whole state of the environment as bytes (see Saved states above).

        :meth:`set_state` (or ``reset(options={"state": ...})``) on an environment
        of the same configuration, in this process or another, continues from it
        bit for bit: the same observations, rewards, terminations, truncations
        and infos for the same actions.
        """
        return self._live_core().get_state([0])[0]

    def set_state(self, state: bytes) -> None:
        """Puts the environment in the state ``state`` (from :meth:`get_state`).

        The next ``step`` continues from it; the next ``reset()`` without a seed
        continues the state's random stream.

        Raises:
            TypeError: ``state`` is not bytes.
            StateError: truncated or corrupted bytes, another format or package
                version, or another configuration; the message says which (a
                ValueError; the environment is unchanged).
        """
        self._live_core().set_state([0], [_common.check_state(state)])
        self._seeded = True

    def _face_state(self) -> dict[str, Any]:
        return {"seeded": self._seeded, "np_random": self._np_random}

    def _restore_face_state(self, face: dict[str, Any]) -> None:
        self._seeded = bool(face.get("seeded", True))
        if face.get("np_random") is not None:
            self._np_random = face["np_random"]

    # Gymnasium 1.2 types the frame as an unbound TypeVar (an override error), 1.4 does not.
    def render(self) -> NDArray[np.uint8] | None:  # type: ignore[override, unused-ignore]
        """The current state as a uint8 ``[height, width, 3]`` RGB frame (None without a mode).

        A fresh array each call, drawn in Rust on the CPU (about 7 ms at 640 x 480).
        After the step that ends an episode it shows that episode's last state
        (a fall, say) until ``reset()``.

        With ``render_mode="human"`` it returns None and shows the state on the
        browser page (see Rendering above), which the first call serves; ``reset``
        and ``step`` call it.
        """
        self._live_core()
        if self.render_mode == "human":
            self._render_human([0], self._human_status)
            return None
        return None if self._renderer is None else self._renderer.render(0)

    def _human_status(self) -> str:
        step = int(self._live_core().episode_steps()[0])
        return (
            f"step {step} &middot; t = {step * self.dt:.2f} s &middot; "
            f"reward {self._last_reward:+.4f}"
        )

    def close(self) -> None:
        """Frees the simulation; closing twice is fine."""
        self._close_core()
        super().close()
