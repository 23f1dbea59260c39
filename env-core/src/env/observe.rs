//! The observation: the state written front to back in [`ObsLayout`](crate::task::ObsLayout)'s order, with its noise.

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::{Env, CONTACT_FORCE_N, SCAN_CLEARANCE_M};
use crate::physics::BodyState;
use crate::terrain::ground_height_by_ray;

impl Env {
    /// Writes the observation of the current state (layout of [`ObsLayout`]).
    pub(super) fn write_observation(&mut self, body: &BodyState, obs: &mut [f32]) {
        let (phase, tau) = self.gait_time_in_phase();
        let gait = self.schedule.gait(phase);
        let cycle = gait
            .period_s()
            .map_or(0.0, |p| std::f64::consts::TAU * tau / p);
        // Without a command in effect, the gait's own speed (0 in a turn or a stand).
        let speed = self
            .tracker
            .command_in(phase)
            .unwrap_or_else(|| gait.forward_speed_m_s());
        let command = [speed, self.tracker.heading_error(phase)];
        let o = &self.config.task.observation;
        let rng = &mut self.rng;
        let mut out = ObsWriter { obs, next: 0 };
        out.push_all([cycle.sin(), cycle.cos()]);
        let gravity = body.world_to_body(self.gravity_direction);
        out.push_all(gravity.map(|g| g + gaussian(rng, o.gravity_noise)));
        out.push_all(body.world_to_body(body.linvel_m_s));
        let angvel = body.world_to_body(body.angvel_rad_s);
        out.push_all(angvel.map(|w| w + gaussian(rng, o.angular_velocity_noise_rad_s)));
        out.push(
            body.position_m[2]
                - self
                    .terrain
                    .height_at(body.position_m[0], body.position_m[1]),
        );
        let angles = self.hexapod.joint_angles();
        out.push_all(
            angles
                .iter()
                .flatten()
                .map(|&q| q + gaussian(rng, o.joint_angle_noise_rad)),
        );
        let speeds = self.hexapod.joint_velocities();
        out.push_all(
            speeds
                .iter()
                .flatten()
                .map(|&w| w + gaussian(rng, o.joint_velocity_noise_rad_s)),
        );
        out.push_all(self.previous_action.iter().map(|&a| a as f64));
        let forces = self.hexapod.foot_forces_n();
        out.push_all(forces.map(|f| if f > CONTACT_FORCE_N { 1.0 } else { 0.0 }));
        out.push_all(command);
        if o.route_offset {
            out.push_all(self.tracker.route_offset_m(body));
        }
        if o.height_scan {
            let [x, y, z] = body.position_m;
            let (sin, cos) = body.rpy_rad[2].sin_cos();
            for &ahead in &o.scan_forward_m {
                for &left in &o.scan_lateral_m {
                    let (px, py) = (x + cos * ahead - sin * left, y + sin * ahead + cos * left);
                    let hit =
                        ground_height_by_ray(self.hexapod.world(), px, py, z + SCAN_CLEARANCE_M);
                    out.push(z - hit.unwrap_or_else(|| self.terrain.height_at(px, py)));
                }
            }
        }
        if self.config.task.action.modulation.enabled {
            out.push_all(self.modulation_in_use);
        }
        if o.tracked_speed {
            out.push(self.tracker.speed_m_s());
        }
        if o.phase_time_left {
            out.push(self.phase_time_left_s());
        }
        debug_assert_eq!(out.next, out.obs.len(), "observation matches its layout");
    }
}

impl Env {
    /// Time in s until the plan's current phase ends, on the physics clock
    /// (the plan's: gait modulation runs only the gait's clock faster or
    /// slower). The last phase ends with the episode.
    fn phase_time_left_s(&self) -> f64 {
        let t = self.hexapod.time_s();
        let duration_s = self.config.task.duration_s;
        let end_s = self
            .schedule
            .phase_end_s(self.schedule.phase_at(t))
            .map_or(duration_s, |end_s| end_s.min(duration_s));
        (end_s - t).max(0.0)
    }
}

/// Fills an observation slice front to back.
struct ObsWriter<'a> {
    obs: &'a mut [f32],
    next: usize,
}

impl ObsWriter<'_> {
    fn push(&mut self, value: f64) {
        self.obs[self.next] = value as f32;
        self.next += 1;
    }

    fn push_all(&mut self, values: impl IntoIterator<Item = f64>) {
        for value in values {
            self.push(value);
        }
    }
}

/// A normal sample with standard deviation `std` (0 draws nothing).
fn gaussian(rng: &mut ChaCha8Rng, std: f64) -> f64 {
    if std > 0.0 {
        Normal::new(0.0, std).map_or(0.0, |n| n.sample(rng))
    } else {
        0.0
    }
}
