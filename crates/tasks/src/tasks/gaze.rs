//! Gaze / visual task (3.55): bring a static 3-D point `P` (world) to the normalized image
//! position `s* = (x*, y*)` of a pinhole camera frame (z optical axis, x right, y down).
//!
//! With `P_c = R_cᵀ (P − p_c) = (X, Y, Z)`, `s = (X/Z, Y/Z)` and the camera's LOCAL twist
//! `v_c = J_c q̇` (linear first), `ṡ = L v_c` with the point-feature interaction matrix
//! `L = [−1/Z, 0, x/Z, xy, −(1+x²), y; 0, −1/Z, y/Z, 1+y², −xy, −x]`. At acceleration level
//! `s̈ = L J_c q̈ + L a_c + L̇ v_c`, with `a_c` the camera's LOCAL spatial acceleration at `q̈ = 0`
//! (`d/dt(J_local q̇)`) and `L̇` from `ẋ, ẏ` (the rows of `ṡ`) and `Ż = −v_z − Z(ω_x y − ω_y x)`.
//! Rows: `L J_c q̈ = s̈* − L a_c − L̇ v_c`, `s̈* = −k_p e − k_v ṡ`.
//!
//! **Targets far off the optical axis or behind the camera** (best effort, no error): the image
//! feature needs `Z > 0`, and near `Z = 0` it and `L` blow up. When the target's angle `θ` from
//! the optical axis exceeds `θ_max = acos(0.1) ≈ 84.3°` (`Z < 0.1 ρ`, `ρ = ‖P_c‖`; this includes
//! every target behind the camera, `Z ≤ 0`), the rows above are written for a *virtual* target
//! in the same direction around the axis, pulled onto the cone `θ = θ_max` at the same distance:
//! `P̃_c = ρ (sin θ_max · (X, Y)/‖(X, Y)‖, cos θ_max)` (for a target exactly behind, `(X, Y) = 0`,
//! the direction `+x` of the camera is taken, so it pans). Its depth is `0.1 ρ > 0` and its
//! image error has the bounded norm `tan θ_max ≈ 9.95`, pointing from the image centre towards
//! the target's direction: the camera turns towards the target at a rate set by the gains, and
//! once the target is within `θ_max` the exact task takes over, continuously (`P̃ = P` on the
//! cone). The reported error is that of the virtual target while it is used
//! ([`Gaze::target_outside_view`]). A target at the camera centre (`ρ < 1e-6` m) has no
//! direction: it is treated as already at `s*` (zero error; the rows only damp the camera's
//! motion). Image targets `s*` are expected inside the cone (`‖s*‖ < tan θ_max`).
use crate::error::TaskError;
use crate::reference::Gains;
use crate::task::{Space, Task, TaskContext, TaskRows};
use crate::tasks::resolve_frame;
use nalgebra::{DMatrix, Matrix2x6, Vector2, Vector3, Vector6};
use osid_rbd::{Model, ReferenceFrame};

pub struct Gaze {
    name: String,
    frame: String,
    frame_id: usize,
    pub target_point: Vector3<f64>,
    pub image_target: Vector2<f64>,
    pub gains: Gains,
    /// When set, the target point is this frame's current world position (read each tick; its
    /// motion is not fed forward, so a moving frame is followed with a lag set by the gains).
    follow: Option<(String, usize)>,
    /// When set, the target point turns from the optical axis (read each tick at the task's
    /// time).
    turn: Option<GazeTurn>,
    err: Vec<f64>,
    /// The last compute used the virtual target on the `θ_max` cone (target off the view).
    outside_view: bool,
    j: DMatrix<f64>,
}

impl Gaze {
    pub fn new(name: &str, camera_frame: &str, target_point: Vector3<f64>, gains: Gains) -> Gaze {
        Gaze {
            name: name.into(),
            frame: camera_frame.into(),
            frame_id: usize::MAX,
            target_point,
            image_target: Vector2::zeros(),
            gains,
            follow: None,
            turn: None,
            err: vec![0.0; 2],
            outside_view: false,
            j: DMatrix::zeros(0, 0),
        }
    }
    /// A gaze that keeps `followed_frame` (e.g. a gripper) at the image centre.
    pub fn following(name: &str, camera_frame: &str, followed_frame: &str, gains: Gains) -> Gaze {
        let mut g = Gaze::new(name, camera_frame, Vector3::zeros(), gains);
        g.follow = Some((followed_frame.into(), usize::MAX));
        g
    }
    pub fn camera_frame(&self) -> &str {
        &self.frame
    }
    pub fn set_target_point(&mut self, p: Vector3<f64>) {
        self.target_point = p;
        self.follow = None;
        self.turn = None;
    }
    /// The target point turns to a point along `turn` (and stays at its end).
    pub fn with_turn(mut self, turn: GazeTurn) -> Self {
        self.turn_to(turn);
        self
    }
    pub fn turn_to(&mut self, turn: GazeTurn) {
        self.follow = None;
        self.target_point = turn.point(turn.t0);
        self.turn = Some(turn);
    }
    /// Whether the last tick's target was more than `θ_max ≈ 84.3°` off the optical axis (or
    /// behind the camera, or at the camera centre), so that the rows were written for a virtual
    /// target (see the module doc).
    pub fn target_outside_view(&self) -> bool {
        self.outside_view
    }
}

/// `cos θ_max`: targets further off the optical axis are pulled onto this cone.
const MIN_COS: f64 = 0.1;

/// The point (camera frame) the rows are written for, and whether it is the virtual one.
fn viewed_point(pc: &Vector3<f64>, image_target: &Vector2<f64>) -> (Vector3<f64>, bool) {
    let rho = pc.norm();
    if !(rho >= 1e-6) {
        return (Vector3::new(image_target.x, image_target.y, 1.0), true);
    }
    if pc.z >= MIN_COS * rho {
        return (*pc, false);
    }
    let rxy = pc.x.hypot(pc.y);
    let (ux, uy) = if rxy > 1e-12 * rho { (pc.x / rxy, pc.y / rxy) } else { (1.0, 0.0) };
    let sin_max = (1.0 - MIN_COS * MIN_COS).sqrt();
    (Vector3::new(rho * sin_max * ux, rho * sin_max * uy, rho * MIN_COS), true)
}

/// Interaction matrix of a point feature.
pub(crate) fn interaction(x: f64, y: f64, z: f64) -> Matrix2x6<f64> {
    Matrix2x6::new(-1.0 / z, 0.0, x / z, x * y, -(1.0 + x * x), y, 0.0, -1.0 / z, y / z, 1.0 + y * y, -x * y, -x)
}

impl Task for Gaze {
    fn name(&self) -> &str {
        &self.name
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn check(&mut self, model: &Model) -> Result<(), TaskError> {
        self.frame_id = resolve_frame(model, &self.frame)?;
        if let Some((name, id)) = &mut self.follow {
            *id = resolve_frame(model, name)?;
        }
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let f = self.frame_id;
        let omc = osid_rbd::frame_placement(ctx.model, ctx.data, f);
        if let Some(g) = &self.turn {
            self.target_point = g.point(ctx.t);
        }
        if let Some((_, id)) = self.follow {
            self.target_point = osid_rbd::frame_placement(ctx.model, ctx.data, id).translation;
        }
        if !self.target_point.iter().all(|c| c.is_finite()) {
            return Err(TaskError::InvalidTask { task: self.name.clone(), reason: "target point is not finite".into() });
        }
        let (pc, outside) = viewed_point(&omc.act_inv_point(&self.target_point), &self.image_target);
        self.outside_view = outside;
        let z = pc.z;
        let (x, y) = (pc.x / z, pc.y / z);
        let l = interaction(x, y, z);
        let vl = osid_rbd::frame_velocity(ctx.model, ctx.data, f, ReferenceFrame::Local);
        let fr = &ctx.model.frames[f];
        let al = fr.placement.act_inv_motion(&ctx.data.a[fr.parent_joint]);
        let vc = Vector6::new(vl.linear.x, vl.linear.y, vl.linear.z, vl.angular.x, vl.angular.y, vl.angular.z);
        let ac = Vector6::new(al.linear.x, al.linear.y, al.linear.z, al.angular.x, al.angular.y, al.angular.z);
        let sd = l * vc;
        let zd = -vl.linear.z - z * (vl.angular.x * y - vl.angular.y * x);
        let (xd, yd) = (sd[0], sd[1]);
        let dz = Matrix2x6::new(1.0 / (z * z), 0.0, -x / (z * z), 0.0, 0.0, 0.0, 0.0, 1.0 / (z * z), -y / (z * z), 0.0, 0.0, 0.0);
        let dx = Matrix2x6::new(0.0, 0.0, 1.0 / z, y, -2.0 * x, 0.0, 0.0, 0.0, 0.0, 0.0, -y, -1.0);
        let dy = Matrix2x6::new(0.0, 0.0, 0.0, x, 0.0, 1.0, 0.0, 0.0, 1.0 / z, 2.0 * y, -x, 0.0);
        let ldot = dz * zd + dx * xd + dy * yd;
        let drift = l * ac + ldot * vc;
        let e = Vector2::new(x, y) - self.image_target;
        let (kp, kv) = self.gains.at(e.norm());
        if self.j.nrows() != 6 || self.j.ncols() != ctx.model.nv {
            self.j = DMatrix::zeros(6, ctx.model.nv);
        }
        osid_rbd::frame_jacobian_into(ctx.model, ctx.data, f, ReferenceFrame::Local, self.j.as_view_mut());
        rows.reset(2, ctx.model.nv);
        for r in 0..2 {
            for c in 0..ctx.model.nv {
                let mut s = 0.0;
                for k in 0..6 {
                    s += l[(r, k)] * self.j[(k, c)];
                }
                rows.a[(r, c)] = s;
            }
            rows.set_eq(r, -kp * e[r] - kv * sd[r] - drift[r]);
        }
        self.err[0] = e[0];
        self.err[1] = e[1];
        Ok(())
    }
    fn error(&self) -> &[f64] {
        &self.err
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
}

/// A gaze target that starts on the camera's optical axis, at the distance of the final point,
/// and turns about the camera's start position to that point along a minimum-jerk rotation
/// (`p(s) = eye + exp(s w) a d`, `w` turning the axis `a` onto the point's direction), so that
/// the image error starts at zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeTurn {
    eye: Vector3<f64>,
    axis: Vector3<f64>,
    turn: Vector3<f64>,
    dist: f64,
    t0: f64,
    duration: f64,
}

impl GazeTurn {
    /// From the camera's placement at `t0` to the world point `to` over `duration` seconds.
    pub fn new(camera: &osid_rbd::SE3, to: Vector3<f64>, t0: f64, duration: f64) -> GazeTurn {
        let axis = camera.rotation.column(2).into_owned();
        let rel = to - camera.translation;
        let dist = rel.norm().max(0.05);
        let dir = rel / dist;
        // Rotation vector turning `axis` onto `dir` (an arbitrary perpendicular for opposite ones).
        let c = axis.cross(&dir);
        let ang = c.norm().atan2(axis.dot(&dir));
        let turn = if c.norm() > 1e-9 {
            c / c.norm() * ang
        } else if ang > 1.0 {
            let p = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            p.cross(&axis).normalize() * ang
        } else {
            Vector3::zeros()
        };
        GazeTurn { eye: camera.translation, axis, turn, dist, t0, duration }
    }
    /// The target point at time `t`.
    pub fn point(&self, t: f64) -> Vector3<f64> {
        let (s, _, _) = crate::reference::min_jerk(t, self.t0, self.duration);
        self.eye + osid_rbd::spatial::exp3(&(self.turn * s)) * self.axis * self.dist
    }
}
