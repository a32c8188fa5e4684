//! What a run writes to the MCAP log: the static layout and each tick's frame.
use crate::metrics;
use crate::spec::Scenario;
use nalgebra::Vector3;
use osid_capture as cap;
use osid_rbd::{Model, Shape};
use osid_sim::{EnvShape, Scene};
use osid_tasks::SolveStatus;

/// Fills the tick's frame: state, joints, links, CoM, the controller's contacts, tasks, levels,
/// solver status and timings.
#[allow(clippy::too_many_arguments)]
pub(super) fn fill_frame(
    fr: &mut cap::TickFrame,
    model: &Model,
    data: &osid_rbd::Data,
    out: &osid_tasks::ControlOutput,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    actuated: &[(usize, usize, bool)],
    body_frames: &[usize],
    t: f64,
) {
    fr.t = t;
    fr.q.extend_from_slice(q);
    fr.v.extend_from_slice(v);
    for (k, &(iq, iv, cont)) in actuated.iter().enumerate() {
        fr.joint_position.push(if cont { q[iq + 1].atan2(q[iq]) } else { q[iq] });
        fr.joint_velocity.push(v[iv]);
        fr.joint_effort.push(tau.get(k).copied().unwrap_or(0.0));
    }
    for &f in body_frames {
        let m = osid_rbd::frame_placement(model, data, f);
        fr.link_poses.push(pose(&m));
    }
    fr.base_height = if model.has_free_flyer { q[2] } else { 0.0 };
    let com = data.com[0];
    fr.com = com.into();
    fr.com_vel = data.vcom.into();
    fr.cp = metrics::capture_point(&com, &data.vcom, model.gravity.linear.z.abs());
    for c in &out.contacts {
        let r = fr.push_contact(&c.name);
        r.points.extend(c.points.iter().map(|p| <[f64; 3]>::from(*p)));
        r.forces.extend(c.forces.iter().map(|p| <[f64; 3]>::from(*p)));
        r.normal_forces.extend_from_slice(&c.normal_forces);
        r.force = c.force.into();
        r.moment = c.moment.into();
        r.cap = c.cap;
    }
    metrics::support_polygon_into(out.contacts.iter().flat_map(|c| c.points.iter()), &mut fr.support_polygon);
    let mut active = 0;
    for r in &out.tasks {
        fr.push_task(&r.name, r.priority, &r.error, r.slack_norm, r.active_rows);
        active += r.active_rows;
    }
    push_levels(fr, out);
    fr.set_status(match &out.status {
        Some(SolveStatus::Optimal) => "optimal",
        Some(SolveStatus::Infeasible(_)) => "infeasible",
        Some(SolveStatus::IterationLimit) => "iteration_limit",
        None => "none",
    });
    fr.iterations = out.iterations;
    fr.n_variables = out.n_variables;
    fr.active_inequalities = active;
    fr.contact_slack = out.contact_slack;
    fr.timings = cap::Timings {
        rbd_us: out.timings.rbd_us,
        formulation_us: out.timings.formulation_us,
        solve_us: out.timings.solve_us,
        total_us: out.timings.total_us,
    };
}

pub fn pose(m: &osid_rbd::SE3) -> cap::Pose {
    let r = nalgebra::Rotation3::from_matrix_unchecked(m.rotation);
    let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
    cap::Pose { translation: m.translation.into(), rotation: [uq.i, uq.j, uq.k, uq.w] }
}

/// The static description of a run for the log: joints, links, geometry, environment.
pub fn layout(sc: &Scenario, model: &Model, scene: &Scene, body_frames: &[usize], dt: f64) -> cap::RunLayout {
    let joints = joint_limits(model);
    let links: Vec<String> = body_frames.iter().map(|&f| model.frames[f].name.clone()).collect();
    let robot_geometry = robot_geometry(model);
    let environment = environment(scene);
    cap::RunLayout {
        robot: model.name.clone(),
        scene: scene.name.clone(),
        nq: model.nq,
        nv: model.nv,
        mass: model.total_mass(),
        dt,
        joints,
        links,
        contact_frames: sc.spec.contacts.iter().map(|c| c.frame.get_ref().clone()).collect(),
        robot_geometry,
        environment,
        force_scale: 1.0 / 500.0,
        extra: serde_json::json!({
            "contacts": sc.spec.contacts.iter().map(|c| {
                let body = model.frame_id(c.frame.get_ref()).map(|f| model.names[model.frames[f].parent_joint].clone()).unwrap_or_default();
                serde_json::json!({ "name": c.name.get_ref(), "frame": c.frame.get_ref(), "body": body })
            }).collect::<Vec<_>>(),
            "scenario": sc.name(),
            "description": sc.spec.description,
            "formulation": sc.spec.controller.formulation.get_ref(),
            "backend": sc.spec.sim.backend.get_ref(),
            "mode": sc.spec.sim.mode.get_ref(),
        }),
    }
}

/// The actuated one-coordinate joints with their limits (±π for a continuous joint).
fn joint_limits(model: &Model) -> Vec<cap::JointLimits> {
    let mut joints = vec![];
    for j in 1..model.njoints {
        if (model.has_free_flyer && j == 1) || model.nvs[j] != 1 {
            continue;
        }
        let iq = model.idx_q[j];
        let iv = model.idx_v[j];
        let cont = model.nqs[j] == 2;
        joints.push(cap::JointLimits {
            name: model.names[j].clone(),
            lower: if cont { -std::f64::consts::PI } else { model.lower_position_limit[iq] },
            upper: if cont { std::f64::consts::PI } else { model.upper_position_limit[iq] },
            velocity: model.velocity_limit[iv],
            effort: model.effort_limit[iv],
        });
    }
    joints
}

/// The robot's visual geometry (its collision geometry if it has none), in link frames.
fn robot_geometry(model: &Model) -> Vec<cap::Geometry> {
    let mut robot_geometry = vec![];
    let shown = if model.geometries.iter().any(|g| g.role == osid_rbd::GeometryRole::Visual) {
        osid_rbd::GeometryRole::Visual
    } else {
        osid_rbd::GeometryRole::Collision
    };
    for g in &model.geometries {
        if g.role != shown {
            continue;
        }
        let Ok(lf) = model.frame_id(&g.link) else { continue };
        let link_m_geom = model.frames[lf].placement.inverse() * g.placement;
        let shape = match &g.shape {
            Shape::Box { size } => cap::Shape::Box { size: (*size).into() },
            Shape::Sphere { radius } => cap::Shape::Sphere { radius: *radius },
            Shape::Cylinder { radius, length } => cap::Shape::Cylinder { radius: *radius, length: *length },
            Shape::Capsule { radius, length } => cap::Shape::Capsule { radius: *radius, length: *length },
            Shape::Mesh { uri, path, scale } => {
                let url = path.as_ref().map(|p| format!("file://{}", p.display())).unwrap_or_else(|| uri.clone());
                let package_url = uri.starts_with("package://").then(|| uri.clone());
                cap::Shape::Mesh { url, package_url, scale: (*scale).into() }
            }
        };
        let c = g.rgba.unwrap_or([0.7, 0.7, 0.75, 1.0]);
        robot_geometry.push(cap::Geometry {
            frame: g.link.clone(),
            name: g.name.clone(),
            shape,
            pose: pose(&link_m_geom),
            color: [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32],
        });
    }
    robot_geometry
}

/// The scene's objects as world geometry.
fn environment(scene: &Scene) -> Vec<cap::Geometry> {
    let mut environment = vec![];
    for o in &scene.objects {
        let (shape, pose_) = match &o.shape {
            EnvShape::Plane { normal, offset } => {
                let z = Vector3::z();
                let n = normal.normalize();
                let rot = nalgebra::Rotation3::rotation_between(&z, &n).unwrap_or_else(nalgebra::Rotation3::identity);
                (cap::Shape::Plane { half_extent: 3.0 }, osid_rbd::SE3::new(rot.into_inner(), n * *offset))
            }
            EnvShape::Box { size } => (cap::Shape::Box { size: (*size).into() }, o.pose),
            EnvShape::Sphere { radius } => (cap::Shape::Sphere { radius: *radius }, o.pose),
            EnvShape::Heightfield { heights, size } => (metrics::heightfield_triangles(heights, *size), o.pose),
            EnvShape::TriMesh { vertices, triangles } => (
                cap::Shape::Triangles { vertices: vertices.iter().map(|v| (*v).into()).collect(), triangles: triangles.clone() },
                o.pose,
            ),
            EnvShape::Convex { points } => (metrics::convex_triangles(points), o.pose),
        };
        environment.push(cap::Geometry { frame: "world".into(), name: o.name.clone(), shape, pose: pose(&pose_), color: [0.55, 0.45, 0.35, 1.0] });
    }
    environment
}

/// One level record per distinct priority (the report's tasks are sorted by priority), with
/// the level's slack norm.
fn push_levels(fr: &mut cap::TickFrame, out: &osid_tasks::ControlOutput) {
    let mut k = 0;
    while k < out.tasks.len() {
        let p = out.tasks[k].priority;
        let mut e = k;
        let mut s2 = 0.0;
        while e < out.tasks.len() && out.tasks[e].priority == p {
            s2 += out.tasks[e].slack_norm * out.tasks[e].slack_norm;
            e += 1;
        }
        fr.push_level(p, s2.sqrt(), out.tasks[k..e].iter().map(|t| t.name.as_str()));
        k = e;
    }
}
