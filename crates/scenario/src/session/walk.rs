//! The session's side of walking: the stack's tick before each solve (its events to the log,
//! its failures end the run) and the walking checks at the end.
use super::{CheckResult, Session};
use crate::error::ScenarioError;
use crate::spec::Scenario;
use crate::walk::{TickInput, WalkingStack};
use osid_rbd::Model;
use osid_tasks::Controller;

/// The walking stack of `sc`, if it walks, checked against the controller's tasks.
pub(super) fn stack(sc: &Scenario, model: &Model, data: &mut osid_rbd::Data, q0: &[f64], ctrl: &mut Controller) -> Result<Option<WalkingStack>, ScenarioError> {
    if sc.spec.walking.is_none() {
        return Ok(None);
    }
    let com = osid_rbd::center_of_mass(model, data, q0, None, None)?;
    osid_rbd::forward_kinematics(model, data, q0)?;
    let mut w = WalkingStack::new(sc, model, data, com)?;
    if let Some(w) = &mut w {
        w.check(sc, ctrl)?;
    }
    Ok(w)
}

impl Session {
    /// The walking stack's tick: references, lift-offs, landings.
    pub(super) fn walk(&mut self) -> Result<(), ScenarioError> {
        let Some(w) = &mut self.walking else { return Ok(()) };
        let c = self.ctrl.data().com[0];
        let inp = TickInput { t: self.t, dt: self.dt, model: &self.model, q: &self.q, sensed: self.plant.contacts(), com: [c.x, c.y] };
        let res = match inp.sensed {
            Some(s) => w.observe_plant(&self.model, &self.q, &self.v, self.t, s).map_err(ScenarioError::from),
            None => Ok(()),
        };
        let res = res.and_then(|_| w.tick(&mut self.ctrl, &inp));
        let events: Vec<_> = w.drain_events().collect();
        let failure = w.failure().map(str::to_string);
        if w.tracing() {
            for (_, name, detail) in &events {
                eprintln!("[walk {:.3}] {name}: {detail}", self.t);
            }
            self.trace_tick();
        }
        for (kind, name, detail) in events {
            self.event(kind, &name, &detail)?;
        }
        if let Err(e) = res {
            let msg = format!("walking failed at t = {:.3} s: {e}", self.t);
            self.fail(msg.clone())?;
            return Err(ScenarioError::Other(msg));
        }
        if let Some(f) = failure {
            self.fail(f)?;
        }
        Ok(())
    }

    /// Diagnosis (env `OSID_WALK_TRACE` = period in ticks): CoM, the walker's ZMP reference, each
    /// foot's sole height and tilt, its sensed points and force, the limits' margins.
    fn trace_tick(&self) {
        let Some(w) = &self.walking else { return };
        let every: u64 = std::env::var("OSID_WALK_TRACE").ok().and_then(|v| v.parse().ok()).unwrap_or(10).max(1);
        let tick = (self.t / self.dt).round() as u64;
        if !tick.is_multiple_of(every) {
            return;
        }
        let r = w.walker().reference();
        let c = self.ctrl.data().com[0];
        let mut line = format!("[trace {:.3}] com ({:.3},{:.3},{:.3}) com_ref ({:.3},{:.3}) zmp_ref ({:.3},{:.3})", self.t, c.x, c.y, c.z, r.com[0], r.com[1], r.zmp[0], r.zmp[1]);
        let sensed = self.plant.contacts().unwrap_or(&[]);
        let (mut fx, mut fy, mut fz) = (0.0, 0.0, 0.0);
        for s in sensed {
            fz += s.force.z;
            fx += s.force.z * s.point.x;
            fy += s.force.z * s.point.y;
        }
        if fz > 1.0 {
            line += &format!(" plant_zmp ({:.3},{:.3}) fz {:.0}", fx / fz, fy / fz, fz);
        }
        for (name, frame) in [("L", "l_sole"), ("R", "r_sole")] {
            let model = self.ctrl.model();
            let Some(f) = model.frames.iter().position(|x| x.name == frame) else { continue };
            let m = osid_rbd::frame_placement(model, self.ctrl.data(), f);
            let n = m.rotation.column(2);
            let j = model.frames[f].parent_joint;
            let pts: Vec<_> = sensed.iter().filter(|s| s.joint == j && s.force.z > 0.5).collect();
            let f: f64 = pts.iter().map(|s| s.force.z).sum();
            let zs = pts.iter().map(|s| s.point.z).fold((f64::INFINITY, f64::NEG_INFINITY), |a, z| (a.0.min(z), a.1.max(z)));
            line += &format!(" | {name} z {:.3} tilt ({:.1},{:.1})° pts {} f {:.0} z[{:.3},{:.3}]", m.translation.z, -n.y.asin().to_degrees(), n.x.asin().to_degrees(), pts.len(), f, zs.0, zs.1);
        }
        let (lo, hi) = (&self.model.lower_position_limit, &self.model.upper_position_limit);
        for j in 1..self.model.names.len() {
            let i = self.model.idx_q[j];
            let margin = (self.q[i] - lo[i]).min(hi[i] - self.q[i]);
            if self.model.names[j].contains("LEG") && margin < 0.05 {
                line += &format!(" | {} at {:.3} (margin {:.3})", self.model.names[j], self.q[i], margin);
            }
        }
        for tr in &self.ctrl.output().tasks {
            if tr.slack_norm > 1e-6 || tr.name.contains("corner") || std::env::var_os("OSID_WALK_TASKS").is_some() {
                line += &format!(" | {}@{} slack {:.3} act {} err {:.3}", tr.name, tr.priority, tr.slack_norm, tr.active_rows, tr.error.iter().map(|e| e * e).sum::<f64>().sqrt());
            }
        }
        for c in &self.ctrl.output().contacts {
            let pts: Vec<String> = c.points.iter().zip(&c.normal_forces).map(|(p, f)| format!("({:.3},{:.3},{:.3}:{:.0})", p.x, p.y, p.z, f)).collect();
            line += &format!(" | {} {}", c.name, pts.join(""));
        }
        eprintln!("{line}");
    }

    /// The walking report into the summary, and the `[checks]` that read it.
    pub(super) fn walking_checks(&mut self) {
        let Some(w) = &mut self.walking else { return };
        w.close_impacts();
        let r = w.report().clone();
        let c = &self.scenario.spec.checks;
        if let Some(n) = c.min_steps {
            self.summary.checks.push(CheckResult { name: "min_steps".into(), passed: r.steps() >= n, detail: format!("{} steps landed (≥ {n})", r.steps()) });
        }
        if let Some(s) = c.max_stance_slip {
            let detail = format!("stance soles moved at most {:.2} mm (≤ {:.1} mm)", r.max_stance_slip * 1e3, s * 1e3);
            self.summary.checks.push(CheckResult { name: "max_stance_slip".into(), passed: r.max_stance_slip <= s, detail });
        }
        if c.walking_stopped {
            let detail = match r.stopped_at {
                Some(t) => format!("standing in double support from {t:.3} s"),
                None => "the walker never stopped".into(),
            };
            let passed = r.stopped_at.is_some();
            self.summary.checks.push(CheckResult { name: "walking_stopped".into(), passed, detail });
        }
        self.summary.walking = Some(r);
    }
}
