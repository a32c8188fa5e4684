//! The timeline: steps firing at a time, after a delay or on a condition (a task's error, a
//! contact), adding and removing tasks and contacts, moving targets (minimum-jerk poses, points,
//! gaze lines), and the failure reports of a timed-out step or a fall.
use super::{Session, norm, push};
use crate::build;
use crate::error::ScenarioError;
use crate::spec::{Scenario, StepSpec};
use nalgebra::Vector3;
use osid_capture as cap;
use osid_tasks::{SolveStatus, Task};

impl Session {
    pub(super) fn timeline(&mut self) -> Result<(), ScenarioError> {
        let steps = self.scenario.spec.timeline.clone();
        while self.step_idx < steps.len() {
            let st = &steps[self.step_idx];
            let fire = if let Some(at) = &st.at {
                self.t + 1e-12 >= *at.get_ref()
            } else if let Some(a) = &st.after {
                self.t + 1e-12 >= self.last_fired_at + *a.get_ref()
            } else if let Some(w) = &st.when {
                let c = w.get_ref();
                if let (Some(task), Some(eps)) = (&c.task, c.error_below) {
                    let e = self.ctrl.output().tasks.iter().find(|r| &r.name == task.get_ref()).map(|r| norm(&r.error));
                    self.tick > 0 && e.is_some_and(|e| e < eps)
                } else if let Some(f) = &c.contact {
                    let fid = self.model.frame_id(f.get_ref()).unwrap_or(0);
                    self.touching.frame_fz(&self.model, fid) >= c.min_force.unwrap_or(1.0)
                } else {
                    false
                }
            } else {
                true
            };
            if !fire {
                if let (Some(_), Some(to)) = (&st.when, st.timeout)
                    && self.t > self.step_armed_at + to
                {
                    self.timeout(st, to)?;
                }
                return Ok(());
            }
            self.fire(st)?;
            self.step_idx += 1;
            self.summary.steps_fired = self.step_idx;
            self.last_fired_at = self.t;
            self.step_armed_at = self.t;
            if self.ended {
                return Ok(());
            }
        }
        Ok(())
    }

    fn timeout(&mut self, st: &StepSpec, to: f64) -> Result<(), ScenarioError> {
        let out = self.ctrl.output();
        let worst = infeasible_tasks(out);
        let what = st.when.as_ref().map(|w| {
            let c = w.get_ref();
            match (&c.task, &c.contact) {
                (Some(t), _) => format!("task `{}` error below {}", t.get_ref(), c.error_below.unwrap_or(0.0)),
                (_, Some(f)) => format!("contact at `{}`", f.get_ref()),
                _ => String::new(),
            }
        });
        let line = st.when.as_ref().map(|w| self.scenario.source.line_col(w.span().start).0).unwrap_or(0);
        let cond_task = st.when.as_ref().and_then(|w| w.get_ref().task.as_ref().map(|t| t.get_ref().clone()));
        // The task the condition waits for, if infeasible, else the highest infeasible task that
        // is not the lowest (posture-like) level.
        let min_prio = worst.iter().map(|w| w.1).max();
        let blame = cond_task
            .as_ref()
            .and_then(|ct| worst.iter().find(|w| &w.0 == ct).cloned())
            .or_else(|| worst.iter().find(|w| Some(w.1) != min_prio || worst.len() == 1).cloned());
        let detail = match &blame {
            Some((n, p, s)) => format!("task `{n}` (level {p}) stayed infeasible, slack norm {s:.4}"),
            None => "no task reported infeasible".into(),
        };
        let msg = format!(
            "{}:{line}: timeline step {} timed out after {to} s waiting for {}: {detail}",
            self.scenario.source.path.display(),
            self.step_idx + 1,
            what.unwrap_or_default()
        );
        self.summary.infeasible = worst;
        self.fail(msg)
    }

    /// What the controller was doing when the robot fell: the timeline step it waited for (a
    /// task's error, with its current value) and the tasks infeasible on that tick (also kept
    /// in [`RunSummary::infeasible`]), so that a fall is never a silent failure.
    pub(super) fn fall_context(&mut self) -> String {
        let out = self.ctrl.output();
        let worst = infeasible_tasks(out);
        let mut ctx = String::new();
        if let Some(st) = self.scenario.spec.timeline.get(self.step_idx)
            && let Some(w) = &st.when
            && let Some(task) = &w.get_ref().task
        {
            let name = task.get_ref();
            let err = out.tasks.iter().find(|r| &r.name == name).map(|r| norm(&r.error));
            let line = self.scenario.source.line_col(w.span().start).0;
            ctx += &format!(
                "; timeline step {} ({}:{line}) was waiting for task `{name}` error below {}{}",
                self.step_idx + 1,
                self.scenario.source.path.display(),
                w.get_ref().error_below.unwrap_or(0.0),
                err.map(|e| format!(" (error {e:.4})")).unwrap_or_default()
            );
        }
        if !worst.is_empty() {
            let min_prio = worst.iter().map(|w| w.1).max();
            let parts: Vec<String> = worst
                .iter()
                .filter(|w| Some(w.1) != min_prio || worst.len() == 1)
                .map(|(n, p, sl)| format!("`{n}` (level {p}) slack {sl:.4}"))
                .collect();
            if !parts.is_empty() {
                ctx += &format!("; infeasible: {}", parts.join(", "));
            }
        }
        self.summary.infeasible = worst;
        ctx
    }

    pub(super) fn fail(&mut self, msg: String) -> Result<(), ScenarioError> {
        self.summary.failure = Some(msg.clone());
        self.ended = true;
        self.event(cap::EventKind::Error, "failure", &msg)
    }

    fn fire(&mut self, st: &StepSpec) -> Result<(), ScenarioError> {
        if let Some(p) = &st.phase {
            self.event(cap::EventKind::Phase, p, "")?;
        }
        let sc = self.scenario.clone();
        for r in &st.remove_task {
            self.ctrl.remove_task(r.get_ref())?;
            self.event(cap::EventKind::TaskRemoved, r.get_ref(), "")?;
        }
        for t in &st.add_task {
            push(&sc, &self.model.clone(), &mut self.ctrl, &self.q.clone(), t, self.t)?;
            self.event(cap::EventKind::TaskAdded, t.name.get_ref(), t.kind.get_ref())?;
        }
        for tg in &st.set_target {
            self.set_target(&sc, tg)?;
        }
        for c in &st.remove_contact {
            let spec = sc.spec.contacts.iter().find(|x| x.name.get_ref() == c.get_ref()).cloned();
            let ramp = spec.map(|s| s.ramp).unwrap_or(0.1);
            self.ctrl.remove_contact(c.get_ref(), ramp, self.t)?;
            self.event(cap::EventKind::ContactRemoved, c.get_ref(), &format!("ramp {ramp} s"))?;
        }
        for c in &st.add_contact {
            let spec = sc.spec.contacts.iter().find(|x| x.name.get_ref() == c.get_ref()).cloned();
            if let Some(spec) = spec {
                let ct = build::contact(&sc, &self.model, &spec)?;
                self.ctrl.add_contact(ct, spec.ramp, self.t)?;
                self.event(cap::EventKind::ContactAdded, c.get_ref(), &format!("ramp {} s", spec.ramp))?;
            }
        }
        if st.stop {
            self.ended = true;
            self.event(cap::EventKind::End, "stop", "timeline stop")?;
        }
        Ok(())
    }

    fn set_target(&mut self, sc: &Scenario, tg: &crate::spec::TargetSpec) -> Result<(), ScenarioError> {
        let name = tg.task.get_ref().clone();
        let model = self.model.clone();
        osid_rbd::forward_kinematics(&model, &mut self.data, &self.q)?;
        osid_rbd::update_frame_placements(&model, &mut self.data);
        let duration = tg.duration.as_ref().map(|d| *d.get_ref());
        let now = self.t;
        let task = self.ctrl.task_mut(&name)?;
        let any = task.as_any_mut().ok_or_else(|| sc.err_at(&tg.task, format!("task `{name}` has no settable target")))?;
        use osid_tasks::tasks::*;
        if duration.is_some() && any.downcast_mut::<Se3>().is_none() && any.downcast_mut::<Gaze>().is_none() && any.downcast_mut::<Com>().is_none() {
            return Err(sc.err_at(&tg.task, format!("set_target: `duration` applies to se3, gaze and com tasks, not to `{name}`")));
        }
        if let Some(se3) = any.downcast_mut::<Se3>() {
            let f = model.frame_id(se3.frame())?;
            let omf = osid_rbd::frame_placement(&model, &self.data, f);
            let cur = se3.target();
            let pos = match (tg.position, tg.offset) {
                (Some(p), _) => Vector3::from(p),
                (None, Some(o)) => omf.translation + Vector3::from(o),
                _ => cur.translation,
            };
            let rot = tg.rpy.map(build::rpy_matrix).unwrap_or(cur.rotation);
            let goal = osid_rbd::SE3::new(rot, pos);
            se3.set_target(goal);
            if let Some(d) = duration {
                se3.reference = build::min_jerk_pose(omf, goal, now, d);
            }
        } else if let Some(g) = any.downcast_mut::<Gaze>() {
            if let Some(p) = tg.point {
                match duration {
                    Some(d) => {
                        let cam = osid_rbd::frame_placement(&model, &self.data, model.frame_id(g.camera_frame())?);
                        g.turn_to(GazeTurn::new(&cam, Vector3::from(p), now, d));
                    }
                    None => g.set_target_point(Vector3::from(p)),
                }
            } else if let Some(f) = &tg.follow {
                let gains = g.gains;
                let cam = g.camera_frame().to_string();
                *g = Gaze::following(&name, &cam, f.get_ref(), gains);
                g.check(&model)?;
            }
        } else if let Some(c) = any.downcast_mut::<Com>() {
            let c0 = osid_rbd::center_of_mass(&model, &mut self.data, &self.q, None, None)?;
            let p = match (tg.position, tg.offset) {
                (Some(p), _) => Vector3::from(p),
                (None, Some(o)) => c0 + Vector3::from(o),
                _ => c0,
            };
            match duration {
                Some(d) => c.reference = build::min_jerk_point(c0, p, now, d),
                None => c.set_target(p),
            }
        } else {
            return Err(sc.err_at(&tg.task, format!("task `{name}` has no settable target")));
        }
        self.event(cap::EventKind::Phase, &format!("target {name}"), "")
    }

}

/// The tasks of the levels the last solve left infeasible: (task, level, slack norm).
fn infeasible_tasks(out: &osid_tasks::ControlOutput) -> Vec<(String, i32, f64)> {
    match &out.status {
        Some(SolveStatus::Infeasible(levels)) => {
            levels.iter().flat_map(|(p, names, slack)| names.iter().map(move |n| (n.clone(), *p, *slack))).collect()
        }
        _ => vec![],
    }
}
