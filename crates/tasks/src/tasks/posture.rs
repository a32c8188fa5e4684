//! Posture task (3.53)–(3.54): `q̈_j = q̈*_j − k_p,j (q_j − q*_j) − k_v,j q̇_j` on any subset of
//! joints, with per-joint gains. The free-flyer block of `J` has 6 columns (velocity dimension).
use crate::error::TaskError;
use crate::task::{Space, Task, TaskContext, TaskRows};
use osid_rbd::{JointKind, Model};

pub struct Posture {
    name: String,
    joints: Vec<String>,
    /// Target angle per selected joint.
    pub target: Vec<f64>,
    pub kp: Vec<f64>,
    pub kv: Vec<f64>,
    idx: Vec<(usize, usize, bool)>, // (idx_q, idx_v, continuous)
    err: Vec<f64>,
}

impl Posture {
    /// All actuated joints (one-DoF joints), target `q*` (length = number of actuated joints).
    pub fn all(name: &str, model: &Model, target: &[f64], kp: f64) -> Posture {
        let joints = model.actuated_joint_names();
        let n = joints.len();
        Posture::new(name, joints, target.to_vec(), vec![kp; n], vec![2.0 * kp.sqrt(); n])
    }
    pub fn new(name: &str, joints: Vec<String>, target: Vec<f64>, kp: Vec<f64>, kv: Vec<f64>) -> Posture {
        Posture { name: name.into(), err: vec![0.0; joints.len()], joints, target, kp, kv, idx: vec![] }
    }
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// One row `y_j = rhs(i, idx_v, e_i)` per joint, `e = q_j − q*_j` (wrapped for a continuous
    /// joint), stored as the task error.
    fn write_rows(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows, rhs: impl Fn(usize, usize, f64, &Posture) -> f64) {
        rows.reset(self.idx.len(), ctx.model.nv);
        for (i, &(iq, iv, cont)) in self.idx.iter().enumerate() {
            let qj = if cont { ctx.q[iq + 1].atan2(ctx.q[iq]) } else { ctx.q[iq] };
            let mut e = qj - self.target[i];
            if cont {
                e = (e + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            }
            self.err[i] = e;
            rows.a[(i, iv)] = 1.0;
            rows.set_eq(i, rhs(i, iv, e, self));
        }
    }
}

impl Task for Posture {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn check(&mut self, model: &Model) -> Result<(), TaskError> {
        let n = self.joints.len();
        for (what, len) in [("target", self.target.len()), ("kp", self.kp.len()), ("kv", self.kv.len())] {
            if len != n {
                return Err(TaskError::WrongDimension { task: self.name.clone(), what, expected: n, got: len });
            }
        }
        self.idx.clear();
        for j in &self.joints {
            let id = model.joint_id(j).map_err(|_| TaskError::UnknownJoint(j.clone()))?;
            match model.joints[id] {
                JointKind::FreeFlyer => {
                    return Err(TaskError::InvalidTask { task: self.name.clone(), reason: format!("'{j}' is the free-flyer") });
                }
                k => self.idx.push((model.idx_q[id], model.idx_v[id], matches!(k, JointKind::RevoluteUnbounded { .. }))),
            }
        }
        if self.target.iter().chain(&self.kp).chain(&self.kv).any(|x| !x.is_finite()) {
            return Err(TaskError::NonFinite("posture target or gains"));
        }
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        self.write_rows(ctx, rows, |i, iv, e, t: &Posture| -t.kp[i] * e - t.kv[i] * ctx.v[iv]);
        Ok(())
    }
    /// `q̇_j = −k (q_j − q*_j)` (the first order of (3.53)–(3.54)).
    fn compute_velocity(&mut self, ctx: &TaskContext<'_>, rate: f64, rows: &mut TaskRows) -> Result<(), TaskError> {
        self.write_rows(ctx, rows, |_, _, e, _| -rate * e);
        Ok(())
    }
    fn error(&self) -> &[f64] {
        &self.err
    }
}
