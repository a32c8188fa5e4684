//! From a [`Scenario`] to the objects of a run: the model, the scene, the initial state, contacts
//! and tasks. Unknown frames and joints are reported at the line that names them.
use crate::error::ScenarioError;
use crate::spec::{ContactSpec, FeedbackSpec, Scenario, TaskEntry};
use nalgebra::{Rotation3, Vector3};
use osid_rbd::{Model, UrdfOptions};
use osid_sim::Scene;
use osid_tasks::{Contact, Friction, MotionFeedback, Start, Task};

pub fn load_model(sc: &Scenario) -> Result<Model, ScenarioError> {
    let r = &sc.spec.robot;
    let (urdf, default_package) = urdf_path(sc)?;
    if !urdf.exists() {
        return Err(sc.err_at(&r.urdf, format!("URDF file not found: {}", urdf.display())));
    }
    let mut package_dirs: Vec<_> = r.package_dirs.iter().map(|d| sc.resolve(d)).collect();
    if package_dirs.is_empty()
        && let Some(gp) = default_package
    {
        package_dirs.push(gp);
    }
    let opts = UrdfOptions {
        free_flyer: r.free_flyer,
        package_dirs,
        allow_massless_bodies: r.allow_massless,
        allow_invalid_inertias: r.allow_invalid_inertias,
    };
    let model = Model::from_urdf_file(&urdf, &opts).map_err(|e| sc.err_at(&r.urdf, format!("{e}")))?;
    if r.armature > 0.0 {
        let arm = vec![r.armature; model.nv];
        let mut a = arm;
        if model.has_free_flyer {
            a[..6].iter_mut().for_each(|x| *x = 0.0);
        }
        return Ok(model.with_armature(&a)?);
    }
    Ok(model)
}

/// The prefix of a URDF taken from example-robot-data's `robots/` directory, e.g.
/// `example-robot-data:talos_data/robots/talos_reduced.urdf`.
pub const ROBOT_DATA_PREFIX: &str = "example-robot-data:";

/// The URDF file of the scenario's robot and the default package directory (the URDF's
/// grandparent; for example-robot-data its `share/` directory, where `package://` URIs resolve).
/// example-robot-data is found from the scenario's directory by
/// [`osid_rbd::robot_data::robots_dir_from`] (`OSID_EXAMPLE_ROBOT_DATA`, a `.venv` there or above,
/// `$VIRTUAL_ENV`).
pub fn urdf_path(sc: &Scenario) -> Result<(std::path::PathBuf, Option<std::path::PathBuf>), ScenarioError> {
    let r = &sc.spec.robot;
    let Some(rel) = r.urdf.get_ref().strip_prefix(ROBOT_DATA_PREFIX) else {
        let urdf = sc.resolve(r.urdf.get_ref());
        let gp = urdf.parent().and_then(|p| p.parent()).map(|p| p.to_path_buf());
        return Ok((urdf, gp));
    };
    let robots = osid_rbd::robot_data::robots_dir_from(&sc.dir).ok_or_else(|| {
        sc.err_at(&r.urdf, "example-robot-data not found: set OSID_EXAMPLE_ROBOT_DATA to its robots/ directory, or `pip install example-robot-data` into .venv (scripts/test does)")
    })?;
    Ok((robots.join(rel), Some(osid_rbd::robot_data::package_dir(&robots))))
}

pub fn load_scene(sc: &Scenario) -> Result<Scene, ScenarioError> {
    match &sc.spec.scene.file {
        Some(f) => {
            let p = sc.resolve(f.get_ref());
            if !p.exists() {
                return Err(sc.err_at(f, format!("scene file not found: {}", p.display())));
            }
            Scene::from_file_seeded(&p, sc.spec.scene.seed).map_err(|e| sc.err_at(f, format!("{e}")))
        }
        None => Ok(Scene::flat(sc.spec.scene.mu.unwrap_or(0.8))),
    }
}

pub fn frame_id(sc: &Scenario, model: &Model, name: &toml::Spanned<String>) -> Result<usize, ScenarioError> {
    model.frame_id(name.get_ref()).map_err(|_| unknown_frame(sc, model, name))
}

/// "unknown frame" at the name's line, with the model's near names.
fn unknown_frame(sc: &Scenario, model: &Model, name: &toml::Spanned<String>) -> ScenarioError {
    let mut known = model.frame_names();
    known.retain(|n| !n.is_empty());
    let hint: Vec<_> = known.iter().filter(|k| similar(k, name.get_ref())).take(3).cloned().collect();
    let hint = if hint.is_empty() { String::new() } else { format!(" (did you mean {}?)", hint.join(", ")) };
    sc.err_at(name, format!("unknown frame `{}` in robot `{}`{hint}", name.get_ref(), model.name))
}

fn similar(a: &str, b: &str) -> bool {
    let (a, b) = (a.to_lowercase(), b.to_lowercase());
    a.contains(&b) || b.contains(&a) || (a.len() > 3 && b.len() > 3 && a[..3] == b[..3])
}

/// Initial configuration: neutral, base pose, joint overrides; with `settle_on_ground`, the base is
/// shifted vertically so that the lowest point of the active contacts lies at z = 0.
pub fn initial_q(sc: &Scenario, model: &Model) -> Result<Vec<f64>, ScenarioError> {
    let init = &sc.spec.initial;
    let mut q = osid_rbd::neutral(model);
    if model.has_free_flyer {
        if let Some(p) = init.base_position {
            q[..3].copy_from_slice(&p);
        }
        if let Some(rpy) = init.base_rpy {
            let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
            let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
            q[3..7].copy_from_slice(&[uq.i, uq.j, uq.k, uq.w]);
        }
    }
    for (name, val) in &init.joints {
        let j = model.joint_id(name).map_err(|_| sc.err_at(val, format!("unknown joint `{name}` in [initial] joints")))?;
        let v = *val.get_ref();
        let (lo, hi) = (model.lower_position_limit[model.idx_q[j]], model.upper_position_limit[model.idx_q[j]]);
        if model.nqs[j] != 1 {
            return Err(sc.err_at(val, format!("joint `{name}` is not a one-dof revolute/prismatic joint")));
        }
        if !(v >= lo && v <= hi) {
            return Err(sc.err_at(val, format!("initial value {v} of `{name}` is outside its limits [{lo}, {hi}]")));
        }
        q[model.idx_q[j]] = v;
    }
    if model.has_free_flyer && init.settle_on_ground {
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(model, &mut data, &q)?;
        osid_rbd::update_frame_placements(model, &mut data);
        let mut zmin = f64::INFINITY;
        for c in sc.spec.contacts.iter().filter(|c| c.active) {
            let f = frame_id(sc, model, &c.frame)?;
            let omf = osid_rbd::frame_placement(model, &data, f);
            for p in contact(sc, model, c)?.points() {
                zmin = zmin.min((omf.rotation * p + omf.translation).z);
            }
        }
        if zmin.is_finite() {
            q[2] -= zmin;
        }
    }
    Ok(q)
}

pub fn contact(sc: &Scenario, model: &Model, c: &ContactSpec) -> Result<Contact, ScenarioError> {
    frame_id(sc, model, &c.frame)?;
    let (name, frame) = (c.name.get_ref().as_str(), c.frame.get_ref().as_str());
    let mut ct = match c.shape.get_ref().as_str() {
        "point" => Contact::point(name, frame),
        "rectangle" => {
            let s = c.size.unwrap_or([0.0, 0.0]);
            Contact::rectangle(name, frame, s[0], s[1])
        }
        _ => Contact::planar(name, frame, c.points.clone().unwrap_or_default().iter().map(|p| Vector3::from(*p)).collect()),
    };
    if let Some(n) = c.normal {
        let n = Vector3::from(n);
        if !(n.norm() > 1e-9) {
            return Err(sc.err_at(&c.name, "contact normal must be non-zero"));
        }
        ct = ct.with_normal(n.normalize());
    }
    if let Some(mu) = c.mu {
        if !(mu > 0.0) || c.generators < 3 {
            return Err(sc.err_at(&c.name, "friction needs mu > 0 and generators ≥ 3"));
        }
        ct = ct.with_friction(Friction::Pyramid { mu, generators: c.generators });
    }
    if let Some(f) = c.min_normal {
        if !(f.is_finite() && f >= 0.0) {
            return Err(sc.err_at(&c.name, format!("min_normal must be finite and ≥ 0, got {f}")));
        }
        ct.min_normal = f;
    }
    if let Some(fb) = &sc.spec.controller.contact_feedback {
        let FeedbackSpec { kp, kd } = *fb.get_ref();
        if !(kp.is_finite() && kd.is_finite() && kp >= 0.0 && kd >= 0.0) {
            return Err(sc.err_at(fb, "contact_feedback: kp and kd must be finite and ≥ 0"));
        }
        ct = ct.with_motion_feedback(Some(MotionFeedback { kp, kd }));
    }
    Ok(ct)
}

pub use osid_tasks::spec::{min_jerk_point, min_jerk_pose, rpy_matrix};

/// Builds a task from its entry, starting from the state `q` at time `now`; errors name the
/// line of the field at fault.
pub fn task(sc: &Scenario, model: &Model, q: &[f64], t: &TaskEntry, now: f64) -> Result<Box<dyn Task>, ScenarioError> {
    t.spec.build(model, Some(Start { q, t: now })).map_err(|e| match e {
        osid_tasks::TaskError::UnknownFrame(f) => {
            let span = crate::spec::value_span(&sc.source.text, &t.span, &f).unwrap_or(t.kind.span());
            unknown_frame(sc, model, &toml::Spanned::new(span, f))
        }
        e => sc.task_error(t, e),
    })
}
