//! This episode's walking plan: the route and headings as the terrain is laid
//! out, each phase's command, and where the plan has the body at a time.

use super::{EpisodeStart, Route, TaskTracker};
use crate::gait::{GaitKind, GaitSchedule};
use crate::terrain::LayoutChange;

/// Where and how the walking plan has the body at one time ([`TaskTracker::planned_pose`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedPose {
    /// The route point, world (x, y) in m.
    pub position_m: [f64; 2],
    /// Its arc length along the route, m.
    pub along_m: f64,
    /// The heading, rad from world +x.
    pub heading_rad: f64,
    /// The plan's phase.
    pub phase: usize,
}

impl TaskTracker {
    /// This episode's route, headings and commands from `episode`'s layout,
    /// command and goal (what [`Self::start`] does first; before it, for
    /// [`Self::planned_pose`]).
    pub fn lay_out_episode(&mut self, episode: &EpisodeStart) {
        match &episode.layout {
            Some(change) => self.lay_out(change),
            // Back to the config's, should an earlier episode have been drawn.
            None if self.laid_out => self.lay_out(&LayoutChange::default()),
            None => {}
        }
        self.top_height_m = episode.top_height_m;
        self.goal_along_m = match episode.goal_m {
            Some([x, y]) => self.route.locate(x, y).along_m,
            None => self
                .route
                .vertex_arc_lengths_m()
                .last()
                .copied()
                .unwrap_or(0.0),
        };
        self.commands_m_s = if self.config.command.paced_by_route {
            self.paced_commands(episode.goal_m)
        } else {
            self.drawn_commands(episode.command_m_s)
        };
    }

    /// Where and how the plan has the body at plan time `t_s`, on this
    /// episode's route ([`Self::lay_out_episode`] first): a walking phase
    /// walks along the route at its command (else at its gait's nominal
    /// speed, `schedule`'s) and faces the phase's heading; a turn stays where
    /// the walk before it stopped, its heading linear in time from the one
    /// before (0, the start's, before the first phase) to its own; a stand
    /// stays. With `command.paced_by_route` each walk ends where its phase
    /// ends on the route (at the corner, on the landing's middle).
    pub fn planned_pose(&self, t_s: f64, schedule: &GaitSchedule) -> PlannedPose {
        let phases = &self.config.phases;
        let (mut along_m, mut from_heading, mut start_s) = (0.0, 0.0, 0.0);
        for (phase, config) in phases.iter().enumerate() {
            let last = phase + 1 == phases.len();
            let in_phase = last || t_s < start_s + config.duration_s;
            let tau = if in_phase {
                (t_s - start_s).max(0.0)
            } else {
                config.duration_s
            };
            let target = self.headings[phase];
            let heading_rad = match config.gait {
                GaitKind::Straight => {
                    let speed = self.commands_m_s[phase]
                        .unwrap_or_else(|| schedule.gait(phase).forward_speed_m_s());
                    along_m += speed * tau;
                    target
                }
                GaitKind::Turn => {
                    from_heading + (target - from_heading) * (tau / config.duration_s).min(1.0)
                }
                GaitKind::Stand => target,
            };
            if in_phase {
                return PlannedPose {
                    position_m: self.route.point_at(along_m),
                    along_m,
                    heading_rad,
                    phase,
                };
            }
            from_heading = target;
            start_s += config.duration_s;
        }
        unreachable!("the last phase holds every later time (a task has a phase)")
    }

    /// Lays the route and headings out as the terrain is this episode: the
    /// phases from the first turn on turn with the stairs.
    fn lay_out(&mut self, change: &LayoutChange) {
        self.laid_out = true;
        self.route = Route::laid_out(&self.config.route_m, change);
        let first_turn = self
            .config
            .phases
            .iter()
            .position(|p| p.gait == GaitKind::Turn);
        for (i, (heading, phase)) in self
            .headings
            .iter_mut()
            .zip(&self.config.phases)
            .enumerate()
        {
            let turned = first_turn.is_some_and(|t| i >= t);
            *heading = phase.heading_rad + if turned { change.turn_rad } else { 0.0 };
        }
    }

    /// The command in effect in `phase`: the episode's, or with
    /// `command.paced_by_route` the phase's own; only in a walking phase (a
    /// command is for walking: a turn in place or a stand has none).
    pub fn command_in(&self, phase: usize) -> Option<f64> {
        self.commands_m_s[phase]
    }

    /// Whether this episode has a command (in some phase).
    pub(super) fn has_command(&self) -> bool {
        self.commands_m_s.iter().any(Option::is_some)
    }

    pub(super) fn is_walking(&self, phase: usize) -> bool {
        self.config.phases[phase].gait == GaitKind::Straight
    }

    /// The drawn `command` in every walking phase.
    fn drawn_commands(&self, command_m_s: Option<f64>) -> Vec<Option<f64>> {
        (0..self.config.phases.len())
            .map(|phase| command_m_s.filter(|_| self.is_walking(phase)))
            .collect()
    }

    /// Each walking phase's route length over its duration
    /// ([`CommandConfig::paced_by_route`](super::CommandConfig::paced_by_route)),
    /// on this episode's route; the last walking phase ends at `goal_m`
    /// (projected on the route), else at the route's end.
    fn paced_commands(&self, goal_m: Option<[f64; 2]>) -> Vec<Option<f64>> {
        let corners_m = self.route.vertex_arc_lengths_m();
        let last_walk = (0..self.config.phases.len()).rfind(|&p| self.is_walking(p));
        let mut turns = 0;
        let mut from_m = 0.0;
        let mut commands = vec![None; self.config.phases.len()];
        for (phase, config) in self.config.phases.iter().enumerate() {
            if config.gait == GaitKind::Turn {
                turns += 1;
            }
            if !self.is_walking(phase) {
                continue;
            }
            let to_m = if Some(phase) == last_walk {
                goal_m.map_or(corners_m[corners_m.len() - 1], |[x, y]| {
                    self.route.locate(x, y).along_m
                })
            } else {
                corners_m[(turns + 1).min(corners_m.len() - 1)]
            };
            // A phase with nothing to walk has no command (it is relative).
            commands[phase] = Some((to_m - from_m) / config.duration_s).filter(|&c| c > 0.0);
            from_m = to_m;
        }
        commands
    }
}
