//! The scenario's `[checks]`, each a [`Monitor`]: built from its spec entry, it observes every
//! tick through a read-only [`TickView`] and, at the end, writes its measure into the
//! [`RunSummary`] and appends its [`CheckResult`]s. Some monitors always run (their measure is
//! part of every report: base height, joint limits, contact forces) and check only when their
//! limit is set.
mod always_in_contact;
mod base_height;
mod com_in_support;
mod contact_transient;
mod final_frame;
mod final_task_error;
mod force_jump;
mod joint_limits;
mod leg_distance;
mod load_sharing;
mod normal_force;
mod slip;
mod timeline;
mod unplanned_force;
mod zmp_in_support;

use crate::error::ScenarioError;
use crate::plant::SensedContact;
use crate::session::{CheckResult, RunSummary};
use crate::spec::Scenario;
use osid_rbd::{Data, Model};
use osid_tasks::ControlOutput;

/// Vertical contact force by robot joint (body): the plant's sensed contacts, or the
/// controller's for a plant that senses none.
#[derive(Clone, Debug, Default)]
pub struct Touching(pub Vec<(usize, f64)>);

impl Touching {
    /// Total vertical force on the body of `frame` (N).
    pub fn frame_fz(&self, model: &Model, frame: usize) -> f64 {
        let j = model.frames[frame].parent_joint;
        self.0.iter().filter(|(jj, _)| *jj == j).map(|(_, f)| f).sum()
    }
}

/// The largest value of a measure so far, with what it was on and when.
#[derive(Default)]
pub(crate) struct Peak {
    pub max: f64,
    pub at: Option<(String, f64)>,
}

impl Peak {
    pub fn raise(&mut self, name: &str, value: f64, t: f64) {
        if value > self.max {
            self.max = value;
            self.at = Some((name.to_string(), t));
        }
    }

    /// Writes the peak into a summary's `(max, at)` and, with a `limit` (N), returns the check
    /// `name`, `what(on, t, max)` describing the peak.
    pub fn report(&self, max: &mut f64, at: &mut Option<(String, f64)>, limit: Option<f64>, name: &str, what: impl Fn(&str, f64, f64) -> String) -> Option<CheckResult> {
        *max = self.max;
        at.clone_from(&self.at);
        let limit = limit?;
        let detail = match &self.at {
            Some((n, t)) => format!("{} (≤ {limit} N)", what(n, *t, self.max)),
            None => format!("none (≤ {limit} N)"),
        };
        Some(CheckResult { name: name.into(), passed: self.max <= limit, detail })
    }
}

/// What a monitor sees of one tick, after the plant took its command.
pub struct TickView<'a> {
    pub tick: usize,
    pub t: f64,
    pub model: &'a Model,
    /// The state the controller saw, and its output.
    pub q: &'a [f64],
    pub v: &'a [f64],
    pub out: &'a ControlOutput,
    /// The controller's workspace (kinematics at `q`).
    pub data: &'a Data,
    pub touching: &'a Touching,
    /// The plant's contacts (empty for a plant that senses none).
    pub sensed: &'a [SensedContact],
}

/// What a monitor sees at the end of the run.
pub struct RunEnd<'a> {
    pub model: &'a Model,
    pub q: &'a [f64],
    /// The last solve's output.
    pub out: &'a ControlOutput,
    pub touching: &'a Touching,
}

/// One end-of-run check of a scenario.
pub trait Monitor {
    fn observe(&mut self, _tick: &TickView<'_>) {}
    /// Writes the monitor's measure into `summary` and appends its check results.
    fn report(&mut self, end: &RunEnd<'_>, summary: &mut RunSummary) -> Result<(), ScenarioError>;
}

/// The monitors of `sc`'s `[checks]` (and the measures every run reports), in report order.
/// `data` is a workspace for the initial kinematics at `q0`.
pub fn monitors(sc: &Scenario, model: &Model, data: &mut Data, q0: &[f64], dt: f64) -> Result<Vec<Box<dyn Monitor>>, ScenarioError> {
    let c = &sc.spec.checks;
    let slip = slip::Slip::new(c, model, data, q0)?;
    let always = always_in_contact::AlwaysInContact::new(c, model)?;
    let final_frame = final_frame::FinalFrame::new(sc, model)?;
    let sharing = load_sharing::LoadSharing::new(sc, model, dt)?;
    let unplanned = unplanned_force::UnplannedForce::new(sc, model)?;
    let mut m: Vec<Box<dyn Monitor>> = vec![
        Box::new(final_task_error::FinalTaskError::new(c)),
        Box::new(base_height::BaseHeight::new(c)),
    ];
    m.extend(always.map(|x| Box::new(x) as Box<dyn Monitor>));
    m.extend(slip.map(|x| Box::new(x) as Box<dyn Monitor>));
    if c.timeline_completed {
        m.push(Box::new(timeline::TimelineCompleted));
    }
    m.push(Box::new(joint_limits::JointLimits::new(c, model)));
    m.extend(final_frame.map(|x| Box::new(x) as Box<dyn Monitor>));
    m.extend(sharing.map(|x| Box::new(x) as Box<dyn Monitor>));
    m.push(Box::new(unplanned));
    m.push(Box::new(force_jump::ForceJump::new(c)));
    m.push(Box::new(contact_transient::ContactTransient::new(sc, model, dt)?));
    m.extend(com_in_support::ComInSupport::new(c).map(|x| Box::new(x) as Box<dyn Monitor>));
    m.push(Box::new(normal_force::NormalForce::default()));
    m.extend(zmp_in_support::ZmpInSupport::new(sc, model)?.map(|x| Box::new(x) as Box<dyn Monitor>));
    m.extend(leg_distance::LegDistance::new(sc, model)?.map(|x| Box::new(x) as Box<dyn Monitor>));
    Ok(m)
}
