//! A walking plan: analytic gaits one after another (the phases of Table 2).
//!
//! A gait starts from whatever pose the previous phase left (or, for the first
//! phase, from the gait's own starting pose). A leg already where the new gait
//! starts it follows the gait at once; any other leg holds still, on the
//! ground, until its first swing, and during that swing blends from where it
//! stood into the gait. That is the paper's own start of the turn (section
//! 3.2): "both sets of legs are in the supporting phase in the initial
//! position", legs 1, 3, 5 swing first, then legs 2, 4, 6.

use crate::gait::{AnalyticGait, GaitGeometry, GaitKind, Modulation};
use crate::robot::LegAngles;

/// Two poses closer than this (rad, per joint) count as the same.
const SAME_POSE_RAD: f64 = 1e-9;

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
        let from = &self.phases[self.phase_at(t)].start_pose;
        self.modulated_joint_targets_from(t, clock_offset_s, m, from)
    }

    /// [`Self::modulated_joint_targets`], the current phase started from
    /// `start_pose` instead of the plan's: where a modulated gait really left
    /// the legs, which the plan's unmodulated pose need not be.
    pub fn modulated_joint_targets_from(
        &self,
        t: f64,
        clock_offset_s: f64,
        m: &Modulation,
        start_pose: &LegAngles,
    ) -> LegAngles {
        let phase = &self.phases[self.phase_at(t)];
        let tau = t - phase.start_s + clock_offset_s;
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
            match gait.first_swing(leg) {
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
