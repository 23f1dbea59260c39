//! A walking plan: analytic gaits one after another (the phases of Table 2).
//!
//! A gait starts from whatever pose the previous phase left (or, for the first
//! phase, from the gait's own starting pose). A leg already where the new gait
//! starts it follows the gait at once; any other leg holds still, on the
//! ground, until its first swing, and during that swing blends from where it
//! stood into the gait. That is the paper's own start of the turn (section
//! 3.2): "both sets of legs are in the supporting phase in the initial
//! position", legs 1, 3, 5 swing first, then legs 2, 4, 6.

use serde::{Deserialize, Serialize};

use crate::gait::{AnalyticGait, GaitGeometry, GaitKind, Modulation};
use crate::robot::mount::NUM_LEGS;
use crate::robot::LegAngles;

/// Two poses closer than this (rad, per joint) count as the same.
const SAME_POSE_RAD: f64 = 1e-9;

/// Where and when on its clock a phase really started, where a modulated gait
/// left the legs off the plan's pose.
///
/// A modulated gait can end its phase mid-stride, one tripod in the air. The
/// new gait then starts its clock where that tripod's first swing begins
/// (`clock_s`: half a period in for tripod B), so the lifted legs swing on
/// and land while the others stand; started at 0, its tripod A would lift
/// while tripod B still held in the air, and the body fell (the course's
/// turn, period x 2: 4 cm down in 0.5 s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseStart {
    /// The legs' pose when the phase began.
    pub pose: LegAngles,
    /// The new gait's clock when the phase began, s.
    pub clock_s: f64,
}

impl PhaseStart {
    /// The start of a phase whose previous gait, on its clock at `previous_s`,
    /// left the legs at `pose`: `gait`'s clock starts at the first swing of a
    /// leg that `previous` had in the air (0 if none was).
    pub fn after(
        previous: &AnalyticGait,
        previous_s: f64,
        gait: &AnalyticGait,
        pose: LegAngles,
    ) -> Self {
        let clock_s = (0..NUM_LEGS)
            .find(|&leg| previous.in_swing(leg, previous_s))
            .and_then(|leg| gait.first_swing(leg))
            .map_or(0.0, |(start, _)| start);
        PhaseStart { pose, clock_s }
    }
}

/// Analytic gaits in sequence, each for a duration.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitSchedule {
    phases: Vec<Phase>,
}

#[derive(Clone, Debug, PartialEq)]
struct Phase {
    gait: AnalyticGait,
    start_s: f64,
    start_pose: LegAngles,
}

impl GaitSchedule {
    /// The phases `(gait, duration in s)` in order; the last one runs on past its end.
    pub fn new(phases: &[(GaitKind, f64)], config: &impl GaitGeometry) -> Self {
        assert!(
            !phases.is_empty(),
            "a schedule needs a phase (validated in TaskConfig)"
        );
        let mut schedule = GaitSchedule {
            phases: Vec::with_capacity(phases.len()),
        };
        let mut start_s = 0.0;
        for &(kind, duration_s) in phases {
            let gait = AnalyticGait::new(kind, config);
            let start_pose = match schedule.phases.last() {
                Some(_) => schedule.joint_targets(start_s),
                None => gait.start_pose(),
            };
            schedule.phases.push(Phase {
                gait,
                start_s,
                start_pose,
            });
            start_s += duration_s;
        }
        schedule
    }

    /// One gait, for ever.
    pub fn single(kind: GaitKind, config: &impl GaitGeometry) -> Self {
        Self::new(&[(kind, f64::INFINITY)], config)
    }

    /// The pose the plan starts from.
    pub fn initial_pose(&self) -> LegAngles {
        self.phases[0].start_pose
    }

    /// Index of the phase at time `t` in s.
    pub fn phase_at(&self, t: f64) -> usize {
        self.phases
            .iter()
            .rposition(|p| t >= p.start_s)
            .unwrap_or(0)
    }

    /// When phase `phase` ends, in s: the next phase's start; `None` for the
    /// last phase, which runs on.
    pub fn phase_end_s(&self, phase: usize) -> Option<f64> {
        self.phases.get(phase + 1).map(|next| next.start_s)
    }

    /// The gait of phase `phase`.
    pub fn gait(&self, phase: usize) -> &AnalyticGait {
        &self.phases[phase].gait
    }

    /// Time in s since phase `phase` began, at time `t`.
    pub fn time_in_phase(&self, phase: usize, t: f64) -> f64 {
        t - self.phases[phase].start_s
    }

    /// The 18 joint targets at time `t` in s.
    pub fn joint_targets(&self, t: f64) -> LegAngles {
        self.modulated_joint_targets(t, 0.0, &Modulation::NONE)
    }

    /// The 18 joint targets at time `t` in s of the phase's gait modulated by
    /// `m`, its clock `clock_offset_s` ahead of `t` (gait modulation runs the
    /// clock at 1 / the period's factor; the phase itself still ends on `t`).
    /// An offset of 0 and [`Modulation::NONE`] give [`Self::joint_targets`].
    pub fn modulated_joint_targets(
        &self,
        t: f64,
        clock_offset_s: f64,
        m: &Modulation,
    ) -> LegAngles {
        let start = PhaseStart {
            pose: self.phases[self.phase_at(t)].start_pose,
            clock_s: 0.0,
        };
        self.modulated_joint_targets_from(t, clock_offset_s, m, &start)
    }

    /// [`Self::modulated_joint_targets_from`] where the current phase started
    /// off the plan's pose (`started`), else [`Self::modulated_joint_targets`].
    pub fn modulated_joint_targets_since(
        &self,
        t: f64,
        clock_offset_s: f64,
        m: &Modulation,
        started: Option<&PhaseStart>,
    ) -> LegAngles {
        match started {
            Some(from) => self.modulated_joint_targets_from(t, clock_offset_s, m, from),
            None => self.modulated_joint_targets(t, clock_offset_s, m),
        }
    }

    /// How the phase at time `t` starts after phase `previous`, whose gait's
    /// clock ran `clock_offset_s` ahead of the plan's and left the legs at
    /// `pose` ([`PhaseStart::after`]).
    pub fn hand_over(
        &self,
        previous: usize,
        t: f64,
        clock_offset_s: f64,
        pose: LegAngles,
    ) -> PhaseStart {
        PhaseStart::after(
            self.gait(previous),
            self.time_in_phase(previous, t) + clock_offset_s,
            self.gait(self.phase_at(t)),
            pose,
        )
    }

    /// [`Self::modulated_joint_targets`], the current phase started as
    /// `started` says instead of as the plan has it: from where a modulated
    /// gait really left the legs, its clock `started.clock_s` in (which
    /// `clock_offset_s` includes).
    pub fn modulated_joint_targets_from(
        &self,
        t: f64,
        clock_offset_s: f64,
        m: &Modulation,
        started: &PhaseStart,
    ) -> LegAngles {
        let phase = &self.phases[self.phase_at(t)];
        let tau = t - phase.start_s + clock_offset_s;
        let start_pose = &started.pose;
        let gait = &phase.gait;
        let now = gait.modulated_joint_targets(tau, m).angles;
        // Whether a leg starts the phase where the plan has it is the plan's
        // question: the paper's gait, not the modulated one, decides.
        let start = gait.joint_targets(0.0).angles;
        std::array::from_fn(|leg| {
            let from = start_pose[leg];
            if same_pose(from, start[leg]) {
                return now[leg];
            }
            match gait.first_swing_from(leg, started.clock_s) {
                Some((swing_start, _)) if tau < swing_start => from,
                Some((swing_start, swing)) if tau < swing_start + swing => {
                    let at_lift_off = gait.modulated_joint_targets(swing_start, m).angles[leg];
                    let blend = smoothstep((tau - swing_start) / swing);
                    std::array::from_fn(|j| {
                        now[leg][j] + (1.0 - blend) * (from[j] - at_lift_off[j])
                    })
                }
                _ => now[leg],
            }
        })
    }
}

fn same_pose(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() < SAME_POSE_RAD)
}

/// 0 at 0, 1 at 1, zero slope at both ends.
fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    0.5 - 0.5 * (std::f64::consts::PI * x).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::is_tripod_a;

    fn config() -> crate::RobotConfig {
        crate::RobotConfig::default()
    }

    #[test]
    fn a_single_straight_gait_is_the_gait() {
        let c = config();
        let schedule = GaitSchedule::single(GaitKind::Straight, &c);
        let gait = AnalyticGait::new(GaitKind::Straight, &c);
        for k in 0..200 {
            let t = 0.05 * k as f64;
            assert_eq!(schedule.joint_targets(t), gait.joint_targets(t).angles);
        }
    }

    #[test]
    fn the_turn_starts_from_the_nominal_stance_with_legs_2_4_6_waiting() {
        let c = config();
        let schedule = GaitSchedule::single(GaitKind::Turn, &c);
        let nominal = AnalyticGait::new(GaitKind::Stand, &c)
            .joint_targets(0.0)
            .angles;
        assert_eq!(schedule.initial_pose(), nominal);
        let half = c.gait.turn.period_s / 2.0;
        for k in 0..10 {
            let t = half * k as f64 / 10.0;
            let q = schedule.joint_targets(t);
            for leg in [1, 3, 5] {
                assert_eq!(q[leg], nominal[leg], "leg {} holds at t = {t}", leg + 1);
            }
        }
        // After its first swing, every leg follows the gait.
        let gait = AnalyticGait::new(GaitKind::Turn, &c);
        let t = 2.0 * c.gait.turn.period_s + 0.3;
        assert_eq!(schedule.joint_targets(t), gait.joint_targets(t).angles);
    }

    #[test]
    fn a_phase_left_with_tripod_b_in_the_air_swings_it_first() {
        let c = config();
        let schedule = GaitSchedule::new(&[(GaitKind::Straight, 24.0), (GaitKind::Turn, 12.0)], &c);
        let (straight, turn) = (schedule.gait(0), schedule.gait(1));
        let half = 0.5 * c.gait.turn.period_s;
        // The straight gait a quarter period into tripod B's swing: B in the air, A down.
        let t_b = 0.5 * straight.period_s().unwrap() + 0.25 * c.gait.straight.swing_time_s;
        assert!((0..NUM_LEGS).all(|leg| straight.in_swing(leg, t_b) != is_tripod_a(leg)));
        let pose = straight.joint_targets(t_b).angles;
        let started = PhaseStart::after(straight, t_b, turn, pose);
        assert_eq!(
            started.clock_s, half,
            "the turn starts where tripod B swings"
        );
        let at = |s: f64| {
            schedule.modulated_joint_targets_from(24.0 + s, half, &Modulation::NONE, &started)
        };
        assert_eq!(at(0.0), pose, "the handover is continuous");
        for k in 1..20 {
            let s = half * k as f64 / 20.0;
            let q = at(s);
            for leg in (0..NUM_LEGS).filter(|&leg| is_tripod_a(leg)) {
                assert_eq!(
                    q[leg], pose[leg],
                    "tripod A stands while B swings, leg {leg} at {s}"
                );
            }
            assert!(
                (0..NUM_LEGS).any(|leg| q[leg] != pose[leg]),
                "tripod B moves at {s}"
            );
        }
        // A phase left at a whole period (or unmodulated) starts at the clock's 0, as before.
        let whole = PhaseStart::after(straight, 2.0 * straight.period_s().unwrap(), turn, pose);
        assert_eq!(whole.clock_s, 0.0);
        for leg in 0..NUM_LEGS {
            assert_eq!(turn.first_swing_from(leg, 0.0), turn.first_swing(leg));
        }
    }

    #[test]
    fn targets_are_continuous_across_a_phase_switch() {
        let c = config();
        let schedule = GaitSchedule::new(&[(GaitKind::Straight, 24.0), (GaitKind::Turn, 12.0)], &c);
        let before = schedule.joint_targets(24.0 - 1e-9);
        let after = schedule.joint_targets(24.0);
        for (b, a) in before.iter().flatten().zip(after.iter().flatten()) {
            assert!((a - b).abs() < 1e-6, "{b} -> {a}");
        }
        // ... and through the blended first swing.
        let dt = 1e-4;
        let mut last = after;
        for k in 1..(12.0 / dt) as usize {
            let q = schedule.joint_targets(24.0 + k as f64 * dt);
            for (p, n) in last.iter().flatten().zip(q.iter().flatten()) {
                assert!((n - p).abs() < 1e-3, "jump at t = {}", 24.0 + k as f64 * dt);
            }
            last = q;
        }
    }
}
