//! What a walking run measured: the landings with their contact case, the stance feet's slip
//! (from the plant's state), the velocity tracking over each step, the heading turned, the stop.
use super::impact::{Impact, mean_max};
use super::landing::Case;
use nalgebra::Vector3;
use osid_walking::VelocityCommand;

/// One landing: the step, the foot, how it first touched (flat, one point, two points), when,
/// where, and whether it was above the flat ground (on an obstacle, > 5 mm).
#[derive(Clone, Debug, PartialEq)]
pub struct LandingRecord {
    pub step: usize,
    pub side: &'static str,
    pub case: &'static str,
    pub t: f64,
    pub position: [f64; 3],
    pub on_obstacle: bool,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct WalkingReport {
    pub landings: Vec<LandingRecord>,
    /// Landings by first-touch case: flat, two points, one point.
    pub flat: usize,
    pub two_points: usize,
    pub one_point: usize,
    pub on_obstacle: usize,
    /// Landings that lifted the foot again and moved its footprint (a sole across a stone's
    /// edge that could not be made planar within the ankle's range).
    pub resteps: usize,
    /// Velocity commands clipped to the step limits.
    pub clipped: usize,
    /// MPC periods of double support added while a landing foot was still finding the ground.
    pub holds: usize,
    /// Largest horizontal displacement of a stance sole from where it landed (m).
    pub max_stance_slip: f64,
    /// Per step of steady walking (from the third step after a command change): the CoM's mean
    /// velocity over the step against the command's (world, heading-rotated), m/s.
    pub velocity_error_mean: f64,
    pub velocity_error_max: f64,
    pub velocity_steps: usize,
    /// Heading turned (rad), CoM path length (m).
    pub heading: f64,
    pub distance: f64,
    pub stopped_at: Option<f64>,
    /// Each landing as the plant measured it (impact speed, peak normal force; [`super::impact`]),
    /// in time order.
    pub impacts: Vec<Impact>,
    /// Camera frames fused during the run (`vision_fusion = "during"`).
    pub vision_frames: usize,
    // running state
    last_command: Option<VelocityCommand>,
    steps_since_change: usize,
    step_start: Option<(f64, [f64; 2])>,
    commanded: [f64; 2],
    last_com: Option<[f64; 2]>,
    landed_at: [Option<[f64; 2]>; 2],
    error_sum: f64,
}

impl WalkingReport {
    pub fn steps(&self) -> usize {
        self.landings.len()
    }

    /// One tick: commanded displacement, path length, stance slip of the supporting soles.
    pub fn observe(&mut self, t: f64, dt: f64, com: [f64; 2], heading: f64, cmd: VelocityCommand, soles: [(bool, [f64; 2]); 2]) {
        if self.last_command != Some(cmd) {
            self.last_command = Some(cmd);
            self.steps_since_change = 0;
        }
        let (c, s) = (heading.cos(), heading.sin());
        self.commanded[0] += dt * (c * cmd.vx - s * cmd.vy);
        self.commanded[1] += dt * (s * cmd.vx + c * cmd.vy);
        if let Some(p) = self.last_com {
            self.distance += (com[0] - p[0]).hypot(com[1] - p[1]);
        }
        self.last_com = Some(com);
        self.heading = heading;
        if self.step_start.is_none() {
            self.step_start = Some((t, com));
        }
        for (k, (support, xy)) in soles.iter().enumerate() {
            match (support, self.landed_at[k]) {
                (true, None) => self.landed_at[k] = Some(*xy),
                (true, Some(p)) => self.max_stance_slip = self.max_stance_slip.max((xy[0] - p[0]).hypot(xy[1] - p[1])),
                (false, _) => self.landed_at[k] = None,
            }
        }
    }

    /// The first touch of a step's foot.
    pub fn first_touch(&mut self, step: usize, side: &'static str, case: Case, t: f64, p: Vector3<f64>, ground_z: f64) {
        let on_obstacle = p.z > ground_z + 0.005;
        self.landings.push(LandingRecord { step, side, case: case.name(), t, position: [p.x, p.y, p.z], on_obstacle });
        match case {
            Case::Flat => self.flat += 1,
            Case::TwoPoints => self.two_points += 1,
            Case::OnePoint => self.one_point += 1,
            Case::ReStep => self.resteps += 1,
        }
        self.on_obstacle += on_obstacle as usize;
    }

    /// Takes back the first touch of `step` (its foot lifted again to land elsewhere).
    pub fn retract(&mut self, step: usize) {
        let Some(i) = self.landings.iter().rposition(|l| l.step == step) else { return };
        let l = self.landings.remove(i);
        let n = match l.case {
            "flat" => &mut self.flat,
            "two points" => &mut self.two_points,
            "one point" => &mut self.one_point,
            _ => &mut self.resteps,
        };
        *n = n.saturating_sub(1);
        self.on_obstacle -= l.on_obstacle as usize;
    }

    /// The sole is down: the step's velocity tracking.
    pub fn landed(&mut self, _step: usize, t: f64, _p: Vector3<f64>) {
        let (Some((t0, c0)), Some(c1)) = (self.step_start, self.last_com) else { return };
        let d = t - t0;
        self.steps_since_change += 1;
        let moving = self.last_command.is_some_and(|c| !c.is_zero());
        if d > 1e-3 && self.steps_since_change > 2 && moving {
            let ex = (c1[0] - c0[0]) - self.commanded[0];
            let ey = (c1[1] - c0[1]) - self.commanded[1];
            let e = ex.hypot(ey) / d;
            self.error_sum += e;
            self.velocity_steps += 1;
            self.velocity_error_mean = self.error_sum / self.velocity_steps as f64;
            self.velocity_error_max = self.velocity_error_max.max(e);
        }
        self.step_start = Some((t, c1));
        self.commanded = [0.0, 0.0];
    }

    /// The plant's measure of a landing (same step and foot).
    pub fn impact_of(&self, l: &LandingRecord) -> Option<&Impact> {
        self.impacts.iter().find(|i| i.step == l.step && i.side == l.side)
    }

    /// Lines for the run report.
    pub fn lines(&self) -> Vec<String> {
        let mut v = vec![
            format!(
                "walking: {} steps ({} flat at first touch, {} on two points, {} on one point, {} re-stepped; {} on an obstacle), CoM path {:.2} m, heading {:.1}°",
                self.steps(), self.flat, self.two_points, self.one_point, self.resteps, self.on_obstacle, self.distance, self.heading.to_degrees()
            ),
            format!(
                "walking: velocity error over {} steady steps: mean {:.3} m/s, max {:.3} m/s; stance slip max {:.4} m; {} command(s) clipped",
                self.velocity_steps, self.velocity_error_mean, self.velocity_error_max, self.max_stance_slip, self.clipped
            ),
        ];
        if !self.impacts.is_empty() {
            let (vm, vx, n) = mean_max(self.impacts.iter().map(|i| i.speed));
            let (fm, fx, _) = mean_max(self.impacts.iter().map(|i| i.peak_force));
            let stones = self.impacts.iter().filter(|i| i.on_stone).count();
            v.push(format!(
                "walking: {n} landings measured ({stones} on a stone): impact speed mean {vm:.3} m/s, max {vx:.3} m/s; peak normal force (100 ms) mean {fm:.0} N, max {fx:.0} N"
            ));
        }
        if self.holds > 0 {
            v.push(format!("walking: double support held {} period(s) for a landing foot", self.holds));
        }
        if let Some(t) = self.stopped_at {
            v.push(format!("walking: stopped in double support at {t:.3} s"));
        }
        v
    }
}
