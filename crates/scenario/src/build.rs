//! From a [`Scenario`] to the objects of a run: the model, the scene, the initial state, contacts
//! and tasks. Unknown frames and joints are reported at the line that names them.
use crate::error::ScenarioError;
use crate::spec::{ContactSpec, Scenario, TaskSpec};
use nalgebra::{DVector, Matrix3, Rotation3, Vector2, Vector3};
use osid_rbd::spatial::{exp3, log3};
use osid_rbd::{Data, Model, Motion, SE3, UrdfOptions};
use osid_sim::Scene;
use osid_tasks::tasks::*;
use osid_tasks::{Contact, Friction, Gains, Reference, Sample, Se3Sample, Task, min_jerk};

pub fn load_model(sc: &Scenario) -> Result<Model, ScenarioError> {
    let r = &sc.spec.robot;
    let urdf = sc.resolve(r.urdf.get_ref());
    if !urdf.exists() {
        return Err(sc.err_at(&r.urdf, format!("URDF file not found: {}", urdf.display())));
    }
    let mut package_dirs: Vec<_> = r.package_dirs.iter().map(|d| sc.resolve(d)).collect();
    if package_dirs.is_empty()
        && let Some(gp) = urdf.parent().and_then(|p| p.parent())
    {
        package_dirs.push(gp.to_path_buf());
    }
    let opts = UrdfOptions { free_flyer: r.free_flyer, package_dirs, allow_massless_bodies: r.allow_massless, ..Default::default() };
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

pub fn load_scene(sc: &Scenario) -> Result<Scene, ScenarioError> {
    match &sc.spec.scene.file {
        Some(f) => {
            let p = sc.resolve(f.get_ref());
            if !p.exists() {
                return Err(sc.err_at(f, format!("scene file not found: {}", p.display())));
            }
            Scene::from_file(&p).map_err(|e| sc.err_at(f, format!("{e}")))
        }
        None => Ok(Scene::flat(sc.spec.scene.mu.unwrap_or(0.8))),
    }
}

pub fn frame_id(sc: &Scenario, model: &Model, name: &toml::Spanned<String>) -> Result<usize, ScenarioError> {
    model.frame_id(name.get_ref()).map_err(|_| {
        let mut known = model.frame_names();
        known.retain(|n| !n.is_empty());
        let hint: Vec<_> = known.iter().filter(|k| similar(k, name.get_ref())).take(3).cloned().collect();
        let hint = if hint.is_empty() { String::new() } else { format!(" (did you mean {}?)", hint.join(", ")) };
        sc.err_at(name, format!("unknown frame `{}` in robot `{}`{hint}", name.get_ref(), model.name))
    })
}

fn similar(a: &str, b: &str) -> bool {
    let (a, b) = (a.to_lowercase(), b.to_lowercase());
    a.contains(&b) || b.contains(&a) || (a.len() > 3 && b.len() > 3 && a[..3] == b[..3])
}

pub fn rpy_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner()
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
    Ok(ct)
}

/// A minimum-jerk path from `from` to `to` over `[t0, t0 + duration]`: the position along the
/// straight line, the orientation along the geodesic `R(s) = exp(s w) R₀`, `w = log(R₁ R₀ᵀ)`
/// (world axes, so `ω = ṡ w` and `ω̇ = s̈ w`, the convention of the SE3 task's error
/// `log(R R*ᵀ)`). The reference velocity and acceleration are zero at both ends.
pub fn min_jerk_pose(from: SE3, to: SE3, t0: f64, duration: f64) -> Reference<Se3Sample> {
    let d = to.translation - from.translation;
    let w = log3(&(to.rotation * from.rotation.transpose()));
    Reference::Function(std::sync::Arc::new(move |t| {
        let (s, ds, dds) = min_jerk(t, t0, duration);
        let rot = if s >= 1.0 { to.rotation } else { exp3(&(w * s)) * from.rotation };
        Se3Sample {
            pos: SE3::new(rot, from.translation + d * s),
            vel: Motion::new(d * ds, w * ds),
            acc: Motion::new(d * dds, w * dds),
        }
    }))
}

/// A minimum-jerk line from `from` to `to` over `[t0, t0 + duration]` (e.g. a CoM target).
pub fn min_jerk_point(from: Vector3<f64>, to: Vector3<f64>, t0: f64, duration: f64) -> Reference<Sample> {
    let d = to - from;
    Reference::Function(std::sync::Arc::new(move |t| {
        let (s, ds, dds) = min_jerk(t, t0, duration);
        Sample {
            pos: DVector::from_column_slice((from + d * s).as_slice()),
            vel: DVector::from_column_slice((d * ds).as_slice()),
            acc: DVector::from_column_slice((d * dds).as_slice()),
        }
    }))
}

fn gains(t: &TaskSpec, default_kp: f64) -> Gains {
    let kp = t.kp.unwrap_or(default_kp);
    match t.kd {
        Some(kd) => Gains::Fixed { kp, kv: kd },
        None => Gains::critical(kp),
    }
}

/// Target position: `position`, else the initial value plus `offset`, else the initial value.
fn target3(position: Option<[f64; 3]>, offset: Option<[f64; 3]>, initial: Vector3<f64>) -> Vector3<f64> {
    match (position, offset) {
        (Some(p), _) => Vector3::from(p),
        (None, Some(o)) => initial + Vector3::from(o),
        (None, None) => initial,
    }
}

/// Builds a task. `data` holds the kinematics (and CoM) of the state the task starts from.
pub fn task(sc: &Scenario, model: &Model, data: &mut Data, q: &[f64], t: &TaskSpec, now: f64) -> Result<Box<dyn Task>, ScenarioError> {
    let name = t.name.get_ref().as_str();
    let fid = match &t.frame {
        Some(f) => Some(frame_id(sc, model, f)?),
        None => None,
    };
    let placement = |data: &Data, f: usize| -> SE3 { osid_rbd::frame_placement(model, data, f) };
    osid_rbd::forward_kinematics(model, data, q)?;
    osid_rbd::update_frame_placements(model, data);
    let task: Box<dyn Task> = match t.kind.get_ref().as_str() {
        "se3" => {
            let f = fid.unwrap_or(0);
            let omf = placement(data, f);
            let pos = target3(t.position, t.offset, omf.translation);
            let rot = t.rpy.map(rpy_matrix).unwrap_or(omf.rotation);
            let mut mask = [true; 6];
            if let Some(m) = &t.mask {
                mask = [false; 6];
                for c in m.get_ref() {
                    let k = ["x", "y", "z", "rx", "ry", "rz"].iter().position(|x| x == c).unwrap_or(0);
                    mask[k] = true;
                }
            }
            let task = Se3::new(name, t.frame.as_ref().map(|f| f.get_ref().as_str()).unwrap_or(""), SE3::new(rot, pos), gains(t, 10.0)).with_mask(mask);
            // With `duration`: a minimum-jerk path from the current pose (position along a line,
            // orientation along the geodesic), so the task's reference starts at the frame's pose
            // with zero velocity and acceleration (no force step when the task is added).
            match t.duration {
                Some(d) if d > 0.0 => Box::new(task.with_reference(min_jerk_pose(omf, SE3::new(rot, pos), now, d))),
                _ => Box::new(task),
            }
        }
        "com" => {
            let c0 = osid_rbd::center_of_mass(model, data, q, None, None)?;
            let mut mask = [true; 3];
            if let Some(m) = &t.mask {
                mask = [false; 3];
                for c in m.get_ref() {
                    mask[["x", "y", "z"].iter().position(|x| x == c).unwrap_or(0)] = true;
                }
            }
            Box::new(Com::new(name, target3(t.position, t.offset, c0), gains(t, 20.0)).with_mask(mask))
        }
        "posture" => {
            let names = model.actuated_joint_names();
            let mut target: Vec<f64> = names
                .iter()
                .map(|n| {
                    let j = model.joint_id(n).unwrap_or(0);
                    q[model.idx_q[j]]
                })
                .collect();
            if let Some(js) = &t.joints {
                for (jn, v) in js {
                    let k = names.iter().position(|n| n == jn).ok_or_else(|| sc.err_at(v, format!("unknown joint `{jn}` in posture `{name}`")))?;
                    target[k] = *v.get_ref();
                }
            }
            // `mask`: the subset of joints held (exact names, or prefixes ending in `*`).
            let (names, target) = match &t.mask {
                None => (names, target),
                Some(m) => {
                    let mut keep = vec![false; names.len()];
                    for pat in m.get_ref() {
                        let hit: Vec<usize> = match pat.strip_suffix('*') {
                            Some(pre) => (0..names.len()).filter(|&k| names[k].starts_with(pre)).collect(),
                            None => (0..names.len()).filter(|&k| names[k] == *pat).collect(),
                        };
                        if hit.is_empty() {
                            return Err(sc.err_at(m, format!("posture `{name}`: mask `{pat}` matches no actuated joint")));
                        }
                        for k in hit {
                            keep[k] = true;
                        }
                    }
                    let idx: Vec<usize> = (0..names.len()).filter(|&k| keep[k]).collect();
                    (idx.iter().map(|&k| names[k].clone()).collect(), idx.iter().map(|&k| target[k]).collect())
                }
            };
            let kp = t.kp.unwrap_or(10.0);
            let n = names.len();
            let kv = t.kd.unwrap_or(2.0 * kp.sqrt());
            Box::new(Posture::new(name, names, target, vec![kp; n], vec![kv; n]))
        }
        "gaze" => {
            let cam = t.frame.as_ref().map(|f| f.get_ref().as_str()).unwrap_or("");
            match (&t.follow, t.point) {
                (Some(f), _) => {
                    frame_id(sc, model, f)?;
                    Box::new(Gaze::following(name, cam, f.get_ref(), gains(t, 10.0)))
                }
                (None, Some(p)) => Box::new(Gaze::new(name, cam, Vector3::from(p), gains(t, 10.0))),
                _ => return Err(sc.err_at(&t.kind, "a gaze task needs `point` or `follow`")),
            }
        }
        "joint_position_limits" => {
            let mut l = JointPositionLimits::new(name);
            l.margin = t.margin.unwrap_or(0.0);
            l.preview = t.preview;
            if let Some(z) = t.damping_ratio {
                l.damping_ratio = z;
            }
            Box::new(l)
        }
        "joint_velocity_limits" => Box::new(JointVelocityLimits::new(name)),
        "torque_limits" => Box::new(TorqueLimits::new(name)),
        "torque_regularization" => Box::new(TorqueRegularization::new(name)),
        "force_regularization" => Box::new(ForceRegularization::new(name)),
        "force_rate" => {
            let mut fr = ForceRate::new(name, t.max_rate.unwrap_or(f64::NAN));
            fr.contacts = t.contacts.iter().flatten().map(|c| c.get_ref().clone()).collect();
            Box::new(fr)
        }
        "interpolation" => {
            let f = fid.unwrap_or(0);
            let omf = placement(data, f);
            let target = target3(t.position, t.offset, omf.translation);
            let frame = t.frame.as_ref().map(|f| f.get_ref().as_str()).unwrap_or("");
            Box::new(Interpolation::new(name, frame, target, now + t.duration.unwrap_or(1.0)))
        }
        "capture_point" => {
            let (lo, hi) = (t.lo.unwrap_or([0.0; 2]), t.hi.unwrap_or([0.0; 2]));
            Box::new(CapturePoint::boxed(name, Vector2::from(lo), Vector2::from(hi)))
        }
        other => return Err(sc.err_at(&t.kind, format!("unknown task type `{other}`"))),
    };
    Ok(task)
}
