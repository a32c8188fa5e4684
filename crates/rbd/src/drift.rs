//! Frame drift: the classical acceleration of a frame at `q̈ = 0`, i.e. the `J̇ q̇` term of the
//! acceleration-level task relation (3.37) `ë = J q̈ + J̇ q̇`.
//!
//! From the frame's spatial velocity `(v, ω)` and spatial acceleration `(a, α)` in LOCAL
//! coordinates (run [`crate::forward_kinematics_drift`] first for `q̈ = 0`), the classical
//! acceleration of the frame origin is `(a + ω × v, α)`. Then, as Pinocchio's
//! `getFrameClassicalAcceleration`:
//! * `LOCAL`: `(a + ω × v, α)` — the origin's acceleration `Rᵀ p̈` and `Rᵀ ω̇`;
//! * `LOCAL_WORLD_ALIGNED`: `R · (a + ω × v)`, `R α` — equals `d/dt(J_LWA) q̇` exactly;
//! * `WORLD`: with `(v_o, ω)`, `(a_o, α)` the world-frame spatial velocity and acceleration,
//!   `(a_o + ω × v_o, α)` (the classical acceleration of the body point at the world origin).
use crate::data::Data;
use crate::frames::ReferenceFrame;
use crate::model::Model;
use crate::spatial::Motion;

/// Classical acceleration of `frame` from the current `data.v`, `data.a`.
pub fn frame_classical_acceleration(model: &Model, data: &Data, frame: usize, reference: ReferenceFrame) -> Motion {
    let f = &model.frames[frame];
    let vl = f.placement.act_inv_motion(&data.v[f.parent_joint]);
    let al = f.placement.act_inv_motion(&data.a[f.parent_joint]);
    match reference {
        ReferenceFrame::Local => Motion { linear: al.linear + vl.angular.cross(&vl.linear), angular: al.angular },
        ReferenceFrame::LocalWorldAligned => {
            let r = (data.oMi[f.parent_joint] * f.placement).rotation;
            Motion { linear: r * (al.linear + vl.angular.cross(&vl.linear)), angular: r * al.angular }
        }
        ReferenceFrame::World => {
            let omf = data.oMi[f.parent_joint] * f.placement;
            let vo = omf.act_motion(&vl);
            let ao = omf.act_motion(&al);
            Motion { linear: ao.linear + vo.angular.cross(&vo.linear), angular: ao.angular }
        }
    }
}
