//! The walker: the clock, the gait state machine (standing, the first step's long double
//! support, steps, the stop step), the open-loop CoM integrated under the MPC's first jerk,
//! and one MPC solve per period (§4.4: the WPG gives the CoM, the ZMP and the footprints).
use crate::error::WalkingError;
use crate::lip::{integrate, zmp};
use crate::mpc::{Mpc, ObjectiveForm, WarmStart};
use crate::params::{Timing, WalkingParams};
use crate::schedule::{foot, stop_target, Gait, Horizon, Partial, Situation, SlotUse, Step};
use crate::types::{Clip, Event, Footstep, Phase, Plan, Reference, Side, Swing, VelocityCommand};

/// The walking pattern generator. Starts [`Phase::Standing`] at `t = 0`; a non-zero
/// [`VelocityCommand`] starts walking at the next MPC period, a zero one stops it.
#[derive(Debug, Clone)]
pub struct Walker {
    params: WalkingParams,
    timing: Timing,
    /// Footprints `[left, right]`.
    feet: [Footstep; 2],
    /// A footprint standing on part of its sole (`[left, right]`).
    partial: [Option<Partial>; 2],
    /// The swing foot's footprint was set (it touched down early): its landing keeps it.
    touched: bool,
    gait: Gait,
    /// The command for the next replan.
    cmd: VelocityCommand,
    /// The command of the current plan (the heading integrates its `wz`).
    plan_cmd: VelocityCommand,
    /// Current period index `k` and time into it.
    k: u64,
    tau: f64,
    /// The CoM state per axis at time `seg_tau` of the current period.
    seg: [[f64; 3]; 2],
    seg_tau: f64,
    /// Heading at the start of the current period.
    heading: f64,
    horizon: Horizon,
    mpc: Mpc,
    plan: Plan,
    reference: Reference,
    events: Vec<Event>,
}

/// The share of the step limits a command may use: the footsteps keep a margin to catch up
/// with the CoM. With the whole reach the open-loop walk diverges (defaults, 0.375 m/s: the
/// level-1 residual grows to 1e20 in 15 s); at 96 % it still walks.
pub const TRANSLATION_MARGIN: f64 = 0.9;

fn finite2(v: [f64; 2]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Walker {
    /// A walker standing on `left` and `right` with its CoM at rest above `com`; solves the
    /// first (standing) plan.
    pub fn new(params: WalkingParams, left: Footstep, right: Footstep, com: [f64; 2]) -> Result<Walker, WalkingError> {
        let timing = params.timing()?;
        if !left.is_finite() || !right.is_finite() {
            return Err(WalkingError::NonFinite { what: "initial footprint".into() });
        }
        if !finite2(com) {
            return Err(WalkingError::NonFinite { what: "initial CoM".into() });
        }
        let mpc = Mpc::new(&params, &timing, ObjectiveForm::default());
        let (n, m) = (mpc.samples(), mpc.max_footsteps());
        let feet = [Footstep { side: Side::Left, ..left }, Footstep { side: Side::Right, ..right }];
        let reference = Reference {
            t: 0.0,
            com,
            com_vel: [0.0; 2],
            com_acc: [0.0; 2],
            zmp: com,
            phase: Phase::Standing,
            left: feet[0],
            right: feet[1],
            swing: None,
            heading: 0.0,
        };
        let plan = Plan { footsteps: Vec::with_capacity(m), zmp: Vec::with_capacity(n), com: Vec::with_capacity(n), iterations: 0, solve_us: 0.0 };
        let mut w = Walker {
            params,
            timing,
            feet,
            partial: [None; 2],
            touched: false,
            gait: Gait::Standing,
            cmd: VelocityCommand::default(),
            plan_cmd: VelocityCommand::default(),
            k: 0,
            tau: 0.0,
            seg: [[com[0], 0.0, 0.0], [com[1], 0.0, 0.0]],
            seg_tau: 0.0,
            heading: 0.0,
            horizon: Horizon::new(n, m),
            mpc,
            plan,
            reference,
            events: Vec::with_capacity(16),
        };
        w.heading = crate::schedule::mean_yaw(&w.feet);
        w.replan()?;
        w.update_reference();
        Ok(w)
    }

    /// Sets the velocity command (robot heading frame), used from the next MPC period. A
    /// command beyond what the step limits allow is clipped (the returned [`Clip`] holds the
    /// command applied); a non-finite one is an error.
    pub fn set_command(&mut self, cmd: VelocityCommand) -> Result<Option<Clip>, WalkingError> {
        if !cmd.is_finite() {
            return Err(WalkingError::NonFinite { what: "velocity command".into() });
        }
        let applied = self.clip(cmd);
        self.cmd = applied;
        Ok((applied != cmd).then_some(Clip { requested: cmd, applied }))
    }

    /// The largest command the step limits allow over a step of `ds + ss`: forward
    /// `step_max_forward`, backward `step_max_backward`, sideways half the width range (each
    /// times [`TRANSLATION_MARGIN`]), and `step_max_yaw` of turn per step.
    fn clip(&self, c: VelocityCommand) -> VelocityCommand {
        let p = &self.params;
        let stride = self.timing.step() as f64 * self.timing.period;
        let reach = TRANSLATION_MARGIN / stride;
        let vy = reach * (p.step_max_width - p.step_min_width) / 2.0;
        let wz = p.step_max_yaw / stride;
        VelocityCommand {
            vx: c.vx.clamp(-p.step_max_backward * reach, p.step_max_forward * reach),
            vy: c.vy.clamp(-vy, vy),
            wz: c.wz.clamp(-wz, wz),
        }
    }

    /// Advances the clock by `dt` (which must divide the MPC period), replans at a period
    /// boundary and returns the reference at the new time.
    pub fn tick(&mut self, dt: f64) -> Result<&Reference, WalkingError> {
        if !dt.is_finite() {
            return Err(WalkingError::NonFinite { what: "dt".into() });
        }
        let period = self.timing.period;
        let end = self.tau + dt;
        if dt <= 0.0 || end > period * (1.0 + 1e-9) {
            return Err(WalkingError::InvalidParameter { name: "dt", reason: format!("{dt} s must be > 0 and divide the MPC period {period} s") });
        }
        if end >= period * (1.0 - 1e-9) {
            self.next_period()?;
        } else {
            self.tau = end;
        }
        self.update_reference();
        Ok(&self.reference)
    }

    /// The reference at the current time.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }
    /// The last MPC solution.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }
    /// The lift-offs, landings and stops since the last call.
    pub fn drain_events(&mut self) -> impl Iterator<Item = Event> + '_ {
        self.events.drain(..)
    }
    /// Where a foot really is (e.g. after a compliant landing); later plans start from it.
    /// Non-finite footprints are ignored.
    pub fn set_footprint(&mut self, side: Side, at: Footstep) {
        if at.is_finite() {
            self.feet[side.index()] = Footstep { side, ..at };
            self.partial[side.index()] = None;
            if let Gait::Walking(step) = self.gait
                && step.swing == side
                && self.k >= step.lift
            {
                self.touched = true;
            }
            self.update_reference();
        }
    }
    /// A foot that stands on part of its sole only (the hull of `points`, sole coordinates,
    /// e.g. across an obstacle's edge, §4.4.1): while it supports, the ZMP stays in that hull
    /// (shrunk by the ZMP margin) instead of the sole's rectangle. Fewer than 3 points, or
    /// more than 8, or a degenerate hull: the whole sole, as [`Walker::set_footprint`].
    pub fn set_partial_footprint(&mut self, side: Side, at: Footstep, points: &[[f64; 2]]) {
        self.set_footprint(side, at);
        if at.is_finite() {
            self.partial[side.index()] = Partial::new(&self.feet[side.index()], points, self.params.zmp_margin);
        }
    }
    /// Holds the double support one more MPC period: the next lift-off, and every step after
    /// it, come one period later (e.g. while the foot that just landed is still finding the
    /// ground, §4.4.1). Only before the lift-off's period: returns whether it held.
    pub fn hold(&mut self) -> bool {
        match &mut self.gait {
            Gait::Walking(step) if self.k < step.lift => {
                step.lift += 1;
                step.land += 1;
                self.update_reference();
                true
            }
            _ => false,
        }
    }
    /// Delays the landing of the foot in the air by one MPC period: the single support, and
    /// every step after it, last one period longer (e.g. while the swing foot steps again off
    /// an obstacle it touched, §4.4.1). Only in single support: returns whether it delayed.
    pub fn delay_landing(&mut self) -> bool {
        match &mut self.gait {
            Gait::Walking(step) if self.k >= step.lift && self.k < step.land => {
                step.land += 1;
                self.update_reference();
                true
            }
            _ => false,
        }
    }
    /// The MPC (its last QP and solution).
    pub fn mpc(&self) -> &Mpc {
        &self.mpc
    }
    /// The parameters.
    pub fn params(&self) -> &WalkingParams {
        &self.params
    }
    /// How each period's solve starts (for measurements; default [`WarmStart::Shifted`]).
    pub fn set_warm_start(&mut self, mode: WarmStart) {
        self.mpc.set_warm_start(mode);
    }

    /// How level 1 of the QP holds the cost, and so which solver takes it (default
    /// [`ObjectiveForm::Factored`]); a change rebuilds the QP and its solver (the warm start is
    /// lost) and replans at the current period start's state.
    pub fn set_objective_form(&mut self, form: ObjectiveForm) -> Result<(), WalkingError> {
        if form != self.mpc.objective_form() {
            let mode = self.mpc.warm_start();
            self.mpc = Mpc::new(&self.params, &self.timing, form);
            self.mpc.set_warm_start(mode);
            let (seg, seg_tau) = (self.seg, self.seg_tau);
            self.replan()?;
            (self.seg, self.seg_tau) = (seg, seg_tau);
            self.update_reference();
        }
        Ok(())
    }

    /// Replaces the CoM state at the current time (measured-state feedback); the next plans
    /// start from it.
    pub fn reset_com(&mut self, com: [f64; 2], vel: [f64; 2], acc: [f64; 2]) -> Result<(), WalkingError> {
        if !(finite2(com) && finite2(vel) && finite2(acc)) {
            return Err(WalkingError::NonFinite { what: "CoM state".into() });
        }
        self.seg = [[com[0], vel[0], acc[0]], [com[1], vel[1], acc[1]]];
        self.seg_tau = self.tau;
        self.update_reference();
        Ok(())
    }

    /// The jerks of the current period (the plan's first sample).
    fn jerk(&self) -> [f64; 2] {
        let x = self.mpc.solution();
        [x[0], x[self.mpc.samples()]]
    }

    /// The period boundary: the CoM at its end, the gait events, the new plan.
    fn next_period(&mut self) -> Result<(), WalkingError> {
        let (j, period) = (self.jerk(), self.timing.period);
        let dt = period - self.seg_tau;
        self.seg = [0, 1].map(|axis| integrate(self.seg[axis], j[axis], dt));
        (self.k, self.tau, self.seg_tau) = (self.k + 1, 0.0, 0.0);
        self.heading += self.plan_cmd.wz * period;
        self.horizon.shift_slots = false;
        self.advance_gait();
        self.replan()
    }

    /// The gait transitions at the new period `k`: a landing, the start of walking, the stop
    /// decision, a lift-off.
    fn advance_gait(&mut self) {
        let t = self.k as f64 * self.timing.period;
        if let Gait::Walking(step) = self.gait
            && self.k == step.land
        {
            let i = step.swing.index();
            if !self.touched {
                (self.feet[i], self.partial[i]) = (self.planned_target(&step), None);
            }
            let at = self.feet[i];
            self.touched = false;
            self.events.push(Event::Land { side: step.swing, at, t });
            self.horizon.shift_slots = true;
            self.gait = if step.stop { Gait::Standing } else { Gait::Walking(step.next(&self.timing)) };
            if step.stop {
                self.events.push(Event::Stopped { t });
            }
        }
        let zero = self.cmd.is_zero();
        match &mut self.gait {
            Gait::Standing if !zero => self.gait = Gait::Walking(Step::first(self.k, &self.timing, self.first_swing())),
            Gait::Walking(step) => {
                // A stop turns the step into the stop step only before its lift-off: a foot in
                // the air lands where it was going (pinning its footstep beside the stance foot
                // mid-swing sent TALOS's foot back over its apex), and the stop takes the next
                // step. A new command cancels a stop at any time.
                if !zero {
                    step.stop = false;
                } else if self.k <= step.lift {
                    step.stop = true;
                }
                let step = *step;
                if zero && self.k <= step.lift && self.already_parallel(&step) {
                    self.gait = Gait::Standing;
                    self.events.push(Event::Stopped { t });
                }
            }
            Gait::Standing => {}
        }
        if let Gait::Walking(step) = self.gait
            && self.k == step.lift
        {
            self.events.push(Event::Lift { side: step.swing, t });
        }
    }

    /// The first swing foot from standing: the one on the side of the lateral or turning
    /// command, else the right one.
    fn first_swing(&self) -> Side {
        let c = self.cmd;
        let left = c.vy > VelocityCommand::ZERO || (c.vy.abs() <= VelocityCommand::ZERO && c.wz > VelocityCommand::ZERO);
        if left { Side::Left } else { Side::Right }
    }

    /// Whether the swing foot, not yet lifted, already sits where the stop step would put it.
    fn already_parallel(&self, step: &Step) -> bool {
        let stance = foot(&self.feet, step.swing.other());
        let target = stop_target(&self.params, stance, step.swing);
        let now = foot(&self.feet, step.swing);
        (now.x - target.x).hypot(now.y - target.y) < 1e-6 && crate::schedule::angle_diff(now.yaw, target.yaw).abs() < 1e-6
    }

    /// The landing footprint of the step in progress: the QP's first footstep (the pinned
    /// value exactly for a stop step) with its planned yaw.
    fn planned_target(&self, step: &Step) -> Footstep {
        let x = self.mpc.solution();
        let (fx, fy) = (self.mpc.footsteps(0).start, self.mpc.footsteps(1).start);
        let pos = match self.horizon.slots[0] {
            SlotUse::Pinned => self.horizon.slot_guess[0],
            _ => [x[fx], x[fy]],
        };
        Footstep { side: step.swing, x: pos[0], y: pos[1], yaw: self.horizon.slot_yaw[0] }
    }

    /// One MPC solve at the current period start, and the plan it gives.
    fn replan(&mut self) -> Result<(), WalkingError> {
        self.plan_cmd = self.cmd;
        let situation = Situation { params: &self.params, timing: &self.timing, k: self.k, gait: self.gait, feet: self.feet, heading: self.heading, cmd: self.cmd, partial: self.partial, touched: self.touched };
        situation.fill(&mut self.horizon);
        self.horizon.state = self.seg;
        let start = std::time::Instant::now();
        self.mpc.solve(&self.horizon)?;
        self.plan.solve_us = start.elapsed().as_secs_f64() * 1e6;
        self.plan.iterations = self.mpc.iterations();
        self.fill_plan();
        Ok(())
    }

    fn fill_plan(&mut self) {
        let (mpc, hz, plan) = (&self.mpc, &self.horizon, &mut self.plan);
        let (n, x) = (mpc.samples(), mpc.solution());
        plan.footsteps.clear();
        if let Gait::Walking(step) = self.gait {
            let (fx, fy) = (mpc.footsteps(0), mpc.footsteps(1));
            for j in 0..mpc.max_footsteps() {
                if step.stop && j > 0 {
                    break;
                }
                let pos = if hz.slots[j] == SlotUse::Pinned { hz.slot_guess[j] } else { [x[fx.start + j], x[fy.start + j]] };
                plan.footsteps.push(Footstep { side: hz.slot_side[j], x: pos[0], y: pos[1], yaw: hz.slot_yaw[j] });
            }
        }
        plan.zmp.clear();
        plan.com.clear();
        let p = mpc.predictions();
        for i in 0..n {
            let (jx, jy) = (&x[..n], &x[n..2 * n]);
            plan.zmp.push([p.zmp.predict(i, n, hz.state[0], jx), p.zmp.predict(i, n, hz.state[1], jy)]);
            plan.com.push([p.pos.predict(i, n, hz.state[0], jx), p.pos.predict(i, n, hz.state[1], jy)]);
        }
    }

    /// The reference at the current time: the CoM under the period's constant jerk, the phase,
    /// the feet and the step in progress.
    fn update_reference(&mut self) {
        let (j, period) = (self.jerk(), self.timing.period);
        let hg = self.params.com_height / self.params.gravity;
        let s = [0, 1].map(|a| integrate(self.seg[a], j[a], self.tau - self.seg_tau));
        let target = match self.gait {
            Gait::Walking(step) => Some(self.planned_target(&step)),
            Gait::Standing => None,
        };
        let r = &mut self.reference;
        r.t = (self.k as f64) * period + self.tau;
        r.com = [s[0][0], s[1][0]];
        r.com_vel = [s[0][1], s[1][1]];
        r.com_acc = [s[0][2], s[1][2]];
        r.zmp = [zmp(s[0], hg), zmp(s[1], hg)];
        (r.left, r.right) = (self.feet[0], self.feet[1]);
        r.heading = self.heading + self.plan_cmd.wz * self.tau;
        (r.phase, r.swing) = match self.gait {
            Gait::Standing => (Phase::Standing, None),
            Gait::Walking(step) => {
                let phase = if self.k < step.lift { Phase::Double } else { Phase::Single { stance: step.swing.other() } };
                let swing = Swing {
                    side: step.swing,
                    from: *foot(&self.feet, step.swing),
                    to: target.unwrap_or(*foot(&self.feet, step.swing)),
                    t_lift: step.lift as f64 * period,
                    t_land: step.land as f64 * period,
                };
                (phase, Some(swing))
            }
        };
    }
}
