//! Reduced-coordinate dynamics pieces of the time stepper.
//!
//! Equations of motion with contact impulses `λ` over a step `h` (semi-implicit Euler):
//! ```text
//! M(q) (v⁺ − v) = h (τ − b(q, v)) + Jᵀ(q) λ,        q⁺ = q ⊕ h v⁺
//! ```
//! `M` comes from CRBA and is factorized `M = Lᵀ D L` (osid-rbd's LTDL), so
//! `M⁻¹ = B Bᵀ`, `B = L⁻¹ D^{-½}`: the free velocity is `v_free = v + h B Bᵀ (τ − b)` and the
//! contact response `Δv = B (Bᵀ Jᵀ) λ`.
//!
//! * [`contact_jacobian_t`]: columns of `Jᵀ` for a point contact with frame `(n, t₁, t₂)`:
//!   row `d` of `J` is `dᵀ (J_lin,j + J_ang,j × p)` summed over the joints `j` supporting the
//!   body, with `(J_lin,j, J_ang,j) = ⁰X_j S_j` (world-frame motion subspace).
//! * [`rkmk4_step`]: a 4th-order Runge–Kutta–Munthe-Kaas step of the smooth dynamics
//!   `q̇ = v`, `v̇ = ABA(q, v, τ)` for contact-free steps, with the free-flyer handled on SE(3):
//!   the stage increments `u` live in the Lie algebra and `u̇ = dexp⁻¹_{−u}(v) ≈ v + ½[u, v] +
//!   1/12 [u, [u, v]]` (left-trivialised body twist, Pinocchio's `q ⊕ u = q · exp(u)`). External
//!   forces ([`crate::external`]) are re-evaluated at each stage's configuration (`J_p(q_s)ᵀ F`),
//!   so a world-fixed push keeps the step's fourth order.
use crate::collision::Vec3;
use crate::error::Result;
use crate::external::{ExternalForce, add_generalized_forces};
use nalgebra::DMatrix;
use osid_rbd::{Data, JointKind, Model, Motion};

/// An orthonormal tangent basis `(t₁, t₂)` with `t₁ × t₂ = n`.
pub fn tangent_basis(n: &Vec3) -> (Vec3, Vec3) {
    let a = if n.x.abs() < 0.6 { Vec3::x() } else if n.y.abs() < 0.6 { Vec3::y() } else { Vec3::z() };
    let t1 = (a - n * n.dot(&a)).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// Writes columns `col0..col0+3` of `Jᵀ` (nv × 3m) for a point `p` (world) on `joint`, with
/// contact frame `dirs = [n, t₁, t₂]`. Needs `data.oMi`. Columns of dofs not supporting the joint
/// are set to zero.
pub fn contact_jacobian_t(model: &Model, data: &Data, joint: usize, p: &Vec3, dirs: &[Vec3; 3], jt: &mut DMatrix<f64>, col0: usize) {
    for d in 0..3 {
        jt.column_mut(col0 + d).fill(0.0);
    }
    for &j in &model.supports[joint] {
        let iv = model.idx_v[j];
        for k in 0..model.nvs[j] {
            let w = data.oMi[j].act_motion(&model.joints[j].subspace_col(k));
            let lin = w.linear + w.angular.cross(p);
            for d in 0..3 {
                jt[(iv + k, col0 + d)] = dirs[d].dot(&lin);
            }
        }
    }
}

/// The Delassus operator `W = G Gᵀ` (3m × 3m) from `Gᵀ` (nv × 3m, column `3k + d` for
/// contact `k`'s direction `d`). A column of `Gᵀ = Bᵀ Jᵀ` is nonzero only on the dofs supporting
/// its contact's joint (`Bᵀ` spreads a dof's entry to its ancestors only), and two supports,
/// both paths from the root, share a prefix: `W`'s 3 × 3 block for contacts `a`, `b` sums over
/// the dofs of that prefix (the free-flyer's for two feet, the whole leg for two corners of one
/// sole) instead of over all nv, the nine products of a dof in one pass. `dofs` is scratch (the
/// supports' dofs, root first). Upper blocks computed, then mirrored.
pub fn delassus(model: &Model, cand: &[crate::collision::ContactPoint], gt: &DMatrix<f64>, w: &mut DMatrix<f64>, dofs: &mut SupportDofs) {
    let nv = model.nv;
    let g = gt.as_slice();
    dofs.fill(model, cand);
    let m = cand.len();
    for a in 0..m {
        let da = dofs.of(a);
        let ga: [&[f64]; 3] = std::array::from_fn(|d| &g[(3 * a + d) * nv..(3 * a + d + 1) * nv]);
        for b in a..m {
            let db = dofs.of(b);
            let common = da.iter().zip(db).take_while(|(x, y)| x == y).count();
            let gb: [&[f64]; 3] = std::array::from_fn(|d| &g[(3 * b + d) * nv..(3 * b + d + 1) * nv]);
            let mut s = [[0.0; 3]; 3];
            for &i in &da[..common] {
                let (x, y) = ([ga[0][i], ga[1][i], ga[2][i]], [gb[0][i], gb[1][i], gb[2][i]]);
                for (sr, xr) in s.iter_mut().zip(x) {
                    for (sc, yc) in sr.iter_mut().zip(y) {
                        *sc += xr * yc;
                    }
                }
            }
            for (r, sr) in s.iter().enumerate() {
                for (c, &v) in sr.iter().enumerate() {
                    w[(3 * a + r, 3 * b + c)] = v;
                    w[(3 * b + c, 3 * a + r)] = v;
                }
            }
        }
    }
}

/// The dofs supporting each contact's joint, root first, in one reused buffer.
#[derive(Clone, Debug, Default)]
pub struct SupportDofs {
    dofs: Vec<usize>,
    start: Vec<usize>,
}

impl SupportDofs {
    fn fill(&mut self, model: &Model, cand: &[crate::collision::ContactPoint]) {
        self.dofs.clear();
        self.start.clear();
        self.start.push(0);
        for c in cand {
            for &j in &model.supports[c.joint] {
                let iv = model.idx_v[j];
                self.dofs.extend(iv..iv + model.nvs[j]);
            }
            self.start.push(self.dofs.len());
        }
    }
    fn of(&self, k: usize) -> &[usize] {
        &self.dofs[self.start[k]..self.start[k + 1]]
    }
}

/// Scratch space of [`rkmk4_step`].
#[derive(Clone, Debug, Default)]
pub struct Rk4Work {
    qs: Vec<f64>,
    u: Vec<f64>,
    vs: Vec<f64>,
    ksum: Vec<f64>,
    lsum: Vec<f64>,
    k: Vec<f64>,
    tau: Vec<f64>,
}

fn dexpinv_into(model: &Model, u: &[f64], vel: &[f64], out: &mut [f64]) {
    out.copy_from_slice(vel);
    for j in 1..model.njoints {
        if let JointKind::FreeFlyer = model.joints[j] {
            let iv = model.idx_v[j];
            let um = Motion::from_slice(&u[iv..iv + 6]);
            let vm = Motion::from_slice(&vel[iv..iv + 6]);
            let a1 = um.cross(&vm);
            let a2 = um.cross(&a1);
            let r = vm + a1 * 0.5 + a2 * (1.0 / 12.0);
            out[iv..iv + 6].copy_from_slice(r.to_vec6().as_slice());
        }
    }
}

/// One RKMK4 step of the contact-free dynamics with constant generalized force `tau` (length nv)
/// plus the external forces `ext` at each stage's configuration.
#[allow(clippy::too_many_arguments)]
pub fn rkmk4_step(model: &Model, data: &mut Data, q: &mut [f64], v: &mut [f64], tau: &[f64], ext: &[ExternalForce], h: f64, w: &mut Rk4Work) -> Result<()> {
    let nv = model.nv;
    w.qs.resize(model.nq, 0.0);
    for b in [&mut w.u, &mut w.vs, &mut w.ksum, &mut w.lsum, &mut w.k, &mut w.tau] {
        b.resize(nv, 0.0);
    }
    w.ksum.fill(0.0);
    w.lsum.fill(0.0);
    w.u.fill(0.0);
    w.vs.copy_from_slice(v);
    let coef = [0.5, 0.5, 1.0];
    let weights = [1.0 / 6.0, 2.0 / 6.0, 2.0 / 6.0, 1.0 / 6.0];
    for s in 0..4 {
        // Stage s at q_s = q ⊕ u_s, V_s.
        osid_rbd::integrate(model, q, &w.u, &mut w.qs)?;
        w.tau.copy_from_slice(tau);
        if !ext.is_empty() {
            osid_rbd::forward_kinematics(model, data, &w.qs)?;
            add_generalized_forces(model, data, ext, &mut w.tau);
        }
        let a = osid_rbd::aba(model, data, &w.qs, &w.vs, &w.tau, None)?;
        // K = h dexp⁻¹(u, V), L = h a.
        dexpinv_into(model, &w.u, &w.vs, &mut w.k);
        for i in 0..nv {
            let kk = h * w.k[i];
            let ll = h * a[i];
            w.ksum[i] += weights[s] * kk;
            w.lsum[i] += weights[s] * ll;
            if s < 3 {
                w.u[i] = coef[s] * kk;
                w.vs[i] = v[i] + coef[s] * ll;
            }
        }
    }
    osid_rbd::integrate(model, q, &w.ksum, &mut w.qs)?;
    q.copy_from_slice(&w.qs);
    for i in 0..nv {
        v[i] += w.lsum[i];
    }
    Ok(())
}
