//! The geometric retargeting (4.1)–(4.2): at each sample,
//! `q*(t) = argmin_q Σ_i w_pi ‖p*_qi(t) − p_qi(q)‖ + w_oi θ_i` subject to `q_min ≤ q ≤ q_max`,
//! with the targets of the calibration (4.4).
//!
//! Solved by the kinematic mode of the stack ([`osid_tasks::Kinematic`]): one level holding,
//! per link, an SE(3) position task (rows weighted by `w_p`) and, where the link has one, an
//! orientation task (weighted by `w_o`); the joint bounds on top. Each frame starts from the
//! previous frame's `q` (warm start) and takes Gauss–Newton steps (`dt = 1`, gain 1: a step is
//! the full linearized correction `q ← q ⊕ q̇`) until the step is below a tolerance. The
//! level is damped (Levenberg–Marquardt) so that a stretched limb, whose target is out of reach,
//! does not ask for unbounded steps.
use crate::calibration::Calibration;
use crate::error::{ImitationError, Result};
use osid_mocap::Recording;
use osid_rbd::spatial::log3;
use osid_rbd::{Model, SE3};
use osid_tasks::tasks::Se3;
use osid_tasks::{Gains, Kinematic, KinematicOptions};
use std::sync::Arc;

/// Settings of [`retarget`].
#[derive(Clone, Debug)]
pub struct RetargetOptions {
    /// Gauss–Newton steps at most per frame, and for the first frame (from the reference pose).
    pub iterations: usize,
    pub first_iterations: usize,
    /// A frame is done when the step `‖q̇‖` is below this.
    pub tolerance: f64,
    /// The damping of the link level.
    pub damping: f64,
    /// The joint bounds are shrunk by this margin (rad), so rounding never crosses them.
    pub bound_margin: f64,
    /// Recording frames retargeted: `first..end` every `stride` (frame 0 of the CMU files is a
    /// synthetic T-pose).
    pub first: usize,
    pub end: Option<usize>,
    pub stride: usize,
}

impl Default for RetargetOptions {
    fn default() -> Self {
        RetargetOptions { iterations: 10, first_iterations: 200, tolerance: 1e-6, damping: 1e-2, bound_margin: 1e-9, first: 1, end: None, stride: 1 }
    }
}

/// One link's error over the retargeted frames: position (m, `None` for an orientation-only
/// link) and angle (rad, `None` for a position-only link).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyError {
    pub node: String,
    pub frame: String,
    pub position_rms: Option<f64>,
    pub position_max: Option<f64>,
    pub angle_rms: Option<f64>,
    pub angle_max: Option<f64>,
}

/// The retargeted motion `q*(t)` and its error per body.
#[derive(Clone, Debug)]
pub struct Retargeted {
    /// Recording frame indices and times (s).
    pub frames: Vec<usize>,
    pub times: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub bodies: Vec<BodyError>,
    /// Gauss–Newton steps taken over all frames.
    pub steps: usize,
}

/// Names of a link's two tasks.
fn task_names(i: usize) -> (String, String) {
    (format!("link {i} position"), format!("link {i} orientation"))
}

/// The link level (priority 1) of the kinematic mode: a position and an orientation task per link.
fn link_stack(model: &Arc<Model>, calib: &Calibration, options: &RetargetOptions) -> Result<Kinematic> {
    let kopts = KinematicOptions { dt: 1.0, bound_margin: options.bound_margin, ..Default::default() };
    let mut kin = Kinematic::new(model.clone(), kopts)?;
    let g = Gains::critical(1.0);
    for (i, l) in calib.links.iter().enumerate() {
        let (p, o) = task_names(i);
        if l.position_weight > 0.0 {
            kin.push_task(Box::new(Se3::new(&p, &l.frame, SE3::identity(), g).with_mask([true, true, true, false, false, false])), 1)?;
            kin.set_weight(&p, l.position_weight)?;
        }
        if l.orientation_weight() > 0.0 {
            kin.push_task(Box::new(Se3::new(&o, &l.frame, SE3::identity(), g).with_mask([false, false, false, true, true, true])), 1)?;
            kin.set_weight(&o, l.orientation_weight())?;
        }
    }
    kin.set_level_damping(1, options.damping)?;
    Ok(kin)
}

fn set_target(kin: &mut Kinematic, name: &str, target: SE3) -> Result<()> {
    let t = kin.task_mut(name)?;
    let se3 = t.as_any_mut().and_then(|a| a.downcast_mut::<Se3>()).ok_or_else(|| ImitationError::Invalid(format!("task {name} is not an SE(3) task")))?;
    se3.set_target(target);
    Ok(())
}

/// Running sums of one link's errors.
#[derive(Clone, Copy, Default)]
struct ErrorSums {
    p2: f64,
    pmax: f64,
    a2: f64,
    amax: f64,
}

/// Retargets the recording frames of `options` onto the robot, starting from `q_start` (the
/// calibration's reference configuration): per frame, the targets (4.4), the Gauss–Newton steps
/// of (4.1) from the previous frame's `q`, and the errors at the result.
pub fn retarget(recording: &dyn Recording, model: &Arc<Model>, calib: &Calibration, q_start: &[f64], options: &RetargetOptions) -> Result<Retargeted> {
    let end = options.end.unwrap_or(recording.frames()).min(recording.frames());
    if options.stride == 0 || options.first >= end {
        return Err(ImitationError::Invalid(format!("frames {}..{end} every {}: empty", options.first, options.stride)));
    }
    model.check_q(q_start)?;
    let mut kin = link_stack(model, calib, options)?;
    let mut data = model.create_data();
    let mut q = q_start.to_vec();
    let mut targets = Vec::with_capacity(calib.links.len());
    let mut sums = vec![ErrorSums::default(); calib.links.len()];
    let mut out = Retargeted { frames: vec![], times: vec![], q: vec![], bodies: vec![], steps: 0 };
    for k in (options.first..end).step_by(options.stride) {
        calib.targets(&recording.pose(k)?, &mut targets);
        set_targets(&mut kin, calib, &targets)?;
        let max = if out.q.is_empty() { options.first_iterations } else { options.iterations };
        out.steps += gauss_newton(&mut kin, &mut q, max, options.tolerance)?;
        osid_rbd::forward_kinematics(model, &mut data, &q)?;
        accumulate(model, &data, calib, &targets, &mut sums);
        out.frames.push(k);
        out.times.push(recording.time(k));
        out.q.push(q.clone());
    }
    out.bodies = body_errors(calib, &sums, out.q.len());
    Ok(out)
}

/// Each link's tasks aimed at its target.
fn set_targets(kin: &mut Kinematic, calib: &Calibration, targets: &[SE3]) -> Result<()> {
    for (i, (t, l)) in targets.iter().zip(&calib.links).enumerate() {
        let (p, o) = task_names(i);
        if l.position_weight > 0.0 {
            set_target(kin, &p, *t)?;
        }
        if l.orientation_weight() > 0.0 {
            set_target(kin, &o, *t)?;
        }
    }
    Ok(())
}

/// At most `max` steps `q ← q ⊕ q̇`, until `‖q̇‖ < tol`; returns the number taken.
fn gauss_newton(kin: &mut Kinematic, q: &mut [f64], max: usize, tol: f64) -> Result<usize> {
    for s in 0..max {
        if kin.step(q, 0.0)?.qdot.norm() < tol {
            return Ok(s + 1);
        }
    }
    Ok(max)
}

/// Adds each link's position and angle errors at the placements of `data`.
fn accumulate(model: &Model, data: &osid_rbd::Data, calib: &Calibration, targets: &[SE3], sums: &mut [ErrorSums]) {
    for ((s, f), (t, l)) in sums.iter_mut().zip(calib.frame_ids()).zip(targets.iter().zip(&calib.links)) {
        let m = osid_rbd::frame_placement(model, data, f);
        let ep = (m.translation - t.translation).norm();
        s.p2 += ep * ep;
        s.pmax = s.pmax.max(ep);
        if l.orientation_weight() > 0.0 {
            let a = log3(&(m.rotation * t.rotation.transpose())).norm();
            s.a2 += a * a;
            s.amax = s.amax.max(a);
        }
    }
}

/// RMS and maxima over `n` frames, the position for links with a position target, the angle
/// for links with an orientation.
fn body_errors(calib: &Calibration, sums: &[ErrorSums], n: usize) -> Vec<BodyError> {
    let n = n as f64;
    calib
        .links
        .iter()
        .zip(sums)
        .map(|(l, s)| {
            let (has_p, has_o) = (l.position_weight > 0.0, l.orientation_weight() > 0.0);
            BodyError {
                node: l.node.clone(),
                frame: l.frame.clone(),
                position_rms: has_p.then(|| (s.p2 / n).sqrt()),
                position_max: has_p.then_some(s.pmax),
                angle_rms: has_o.then(|| (s.a2 / n).sqrt()),
                angle_max: has_o.then_some(s.amax),
            }
        })
        .collect()
}

/// The model's neutral configuration with its base lifted so that `sole` is on the floor
/// (`z = 0`): a reference standing pose for the calibration.
pub fn standing(model: &Model, sole: &str) -> Result<Vec<f64>> {
    let f = model.frame_id(sole).map_err(|_| ImitationError::UnknownFrame { link: "standing".into(), frame: sole.into() })?;
    let mut q = osid_rbd::neutral(model);
    let mut data = model.create_data();
    osid_rbd::forward_kinematics(model, &mut data, &q)?;
    q[2] -= osid_rbd::frame_placement(model, &data, f).translation.z;
    Ok(q)
}
