//! The formulations: how task rows over `q̈`, `τ` and `f` become HQP levels over the decision
//! vector. Three variants, same task API:
//!
//! * [`Formulation::Full`] — `x = (q̈, τ, f)`. Top level (3.34): dynamics (3.23)
//!   `M q̈ − Sᵀτ − J_fᵀ f = −b`, contact accelerations (3.3) `C q̈ = −d`, force rows (3.4).
//! * [`Formulation::Reduced`] — Mansard's decoupled `x = (u, ψ)` (digest §D2.10), with
//!   `M⁻¹ = B Bᵀ` from rbd's LTDL (`B` **lower** triangular, so the first form of (3.41) is used):
//!   ```text
//!   G = C B,  V = ker G (QR of Gᵀ),  δ_c = −G⁺ d                    q̈ = B (δ_c + V u)   (3.42)
//!   A_f = S̄ J_fᵀ (6 × nf),  K = ker A_f
//!   f = F_u u + K ψ + f₀,   F_u = A_f⁺ S̄ B⁻ᵀ V,   f₀ = A_f⁺ (S̄ B⁻ᵀ δ_c + S̄ b)         (3.41)
//!   τ = S B⁻ᵀ (δ_c + V u) + S b − S J_fᵀ f                                          (3.45)
//!   ```
//!   (our sign: `f` is the reaction on the robot, `M q̈ + b = Sᵀτ + J_fᵀ f`). The top level is the
//!   force rows only, (3.44): dynamics and contacts hold by construction. Needs
//!   `rank A_f = 6` (≥ 3 non-collinear points in the whole contact set).
//! * [`Formulation::ReducedExplicitForce`] — `x = (u, f)`, top level (3.40)
//!   `S̄ B⁻ᵀ V u − A_f f = −S̄ b − S̄ B⁻ᵀ δ_c` plus the force rows; tolerates a rank-deficient
//!   `A_f` (one or two points).
//!
//! A motion row `lo ≤ A q̈ ≤ hi` becomes `A B V u ∈ [lo, hi] − A B δ_c` in both reduced forms.
use crate::error::TaskError;
use crate::qr::KernelQr;
use nalgebra::{DMatrix, DVector};

/// Which decision vector the controller solves for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    Full,
    Reduced,
    ReducedExplicitForce,
}

impl std::str::FromStr for Formulation {
    type Err = TaskError;
    fn from_str(s: &str) -> Result<Self, TaskError> {
        match s {
            "full" => Ok(Formulation::Full),
            "reduced" => Ok(Formulation::Reduced),
            "reduced_explicit" | "explicit" | "reduced_explicit_force" => Ok(Formulation::ReducedExplicitForce),
            _ => Err(TaskError::InvalidTask { task: "formulation".into(), reason: format!("unknown formulation '{s}' (full, reduced, reduced_explicit)") }),
        }
    }
}

/// The per-tick linear maps from the decision vector `x` to `q̈`, `τ` and `f`:
/// `q̈ = Q x + q0`, `τ = T x + t0`, `f = F x + f0`.
#[derive(Clone, Debug, Default)]
pub struct Maps {
    pub n: usize,
    pub q: DMatrix<f64>,
    pub q0: DVector<f64>,
    pub t: DMatrix<f64>,
    pub t0: DVector<f64>,
    pub f: DMatrix<f64>,
    pub f0: DVector<f64>,
    /// Dimensions of the reduced variables (0 for the full formulation).
    pub nu: usize,
    pub npsi: usize,
    /// Rank of `G = C B` and of `A_f`.
    pub rank_g: usize,
    pub rank_af: usize,
    // workspace
    pub(crate) qr_g: Option<KernelQr>,
    pub(crate) qr_f: Option<KernelQr>,
}

fn set_zero(m: &mut DMatrix<f64>, r: usize, c: usize) {
    if m.nrows() != r || m.ncols() != c {
        *m = DMatrix::zeros(r, c);
    } else {
        m.fill(0.0);
    }
}
fn set_zero_v(v: &mut DVector<f64>, r: usize) {
    if v.len() != r {
        *v = DVector::zeros(r);
    } else {
        v.fill(0.0);
    }
}

/// Inputs of the map construction for one tick.
pub struct MapInputs<'a> {
    pub model: &'a osid_rbd::Model,
    pub data: &'a osid_rbd::Data,
    /// Stacked contact motion rows and drifts.
    pub c: &'a DMatrix<f64>,
    pub d: &'a DVector<f64>,
    /// Stacked force Jacobian.
    pub jf: &'a DMatrix<f64>,
    /// `b(q, v)`.
    pub b: &'a DVector<f64>,
    /// Relative rank tolerance for `G` and `A_f`.
    pub rank_tol: f64,
}

impl Maps {
    /// Full formulation: `x = (q̈, τ, f)`; maps are selections.
    pub fn build_full(&mut self, nv: usize, na: usize, nf: usize) {
        let n = nv + na + nf;
        self.n = n;
        self.nu = 0;
        self.npsi = 0;
        set_zero(&mut self.q, nv, n);
        set_zero(&mut self.t, na, n);
        set_zero(&mut self.f, nf, n);
        set_zero_v(&mut self.q0, nv);
        set_zero_v(&mut self.t0, na);
        set_zero_v(&mut self.f0, nf);
        for i in 0..nv {
            self.q[(i, i)] = 1.0;
        }
        for i in 0..na {
            self.t[(i, nv + i)] = 1.0;
        }
        for i in 0..nf {
            self.f[(i, nv + na + i)] = 1.0;
        }
    }

    /// Reduced formulations. Returns the top-level Newton–Euler rows (3.40) for the explicit
    /// variant in `ne_a`, `ne_b` (`ne_a x = ne_b`), empty for the (u, ψ) form.
    pub fn build_reduced(&mut self, inp: &MapInputs<'_>, explicit: bool, ne_a: &mut DMatrix<f64>, ne_b: &mut DVector<f64>) -> Result<(), TaskError> {
        let m = inp.model;
        let d = inp.data;
        let nv = m.nv;
        if !m.has_free_flyer {
            return Err(TaskError::InvalidTask { task: "formulation".into(), reason: "the reduced formulations need a free-flyer model".into() });
        }
        let na = nv - 6;
        let nf = inp.jf.nrows();
        let mc = inp.c.nrows();
        // G = C B, V = ker G, δc = −G⁺ d.
        let mut g = inp.c.clone();
        osid_rbd::mul_b_right(m, d, &mut g)?;
        let qr = self.qr_g.get_or_insert_with(|| KernelQr::new(nv, mc));
        qr.factor(&g, inp.rank_tol);
        self.rank_g = qr.rank();
        let mut v = DMatrix::zeros(0, 0);
        qr.kernel(&mut v);
        let nu = nv - self.rank_g;
        let mut dc = vec![0.0; nv];
        let negd: Vec<f64> = inp.d.iter().map(|x| -x).collect();
        if mc > 0 {
            qr.min_norm_solve(&negd, &mut dc);
        }
        let dc = DVector::from_vec(dc);
        // B V, B δc, B⁻ᵀ V, B⁻ᵀ δc.
        let mut bv = v.clone();
        osid_rbd::b_mul_mat(m, d, &mut bv)?;
        let mut bdc = dc.clone();
        osid_rbd::b_mul(m, d, bdc.as_mut_slice())?;
        let mut btv = v.clone();
        osid_rbd::b_inv_t_mul_mat(m, d, &mut btv)?;
        let mut btdc = dc.clone();
        osid_rbd::b_inv_t_mul(m, d, btdc.as_mut_slice())?;
        // A_f = S̄ J_fᵀ: first 6 columns of J_f, transposed.
        let af = inp.jf.columns(0, 6).transpose();
        let npsi;
        if explicit {
            npsi = nf;
            self.rank_af = 0;
        } else {
            let qf = self.qr_f.get_or_insert_with(|| KernelQr::new(nf, 6));
            qf.factor(&af, inp.rank_tol);
            self.rank_af = qf.rank();
            if self.rank_af < 6 {
                return Err(TaskError::RankDeficientContacts { rank: self.rank_af });
            }
            npsi = nf - 6;
        }
        let n = nu + npsi;
        self.n = n;
        self.nu = nu;
        self.npsi = npsi;
        // q̈ = B δc + B V u.
        set_zero(&mut self.q, nv, n);
        self.q.columns_mut(0, nu).copy_from(&bv);
        self.q0 = bdc;
        // f.
        set_zero(&mut self.f, nf, n);
        set_zero_v(&mut self.f0, nf);
        if explicit {
            for i in 0..nf {
                self.f[(i, nu + i)] = 1.0;
            }
            // (3.40): S̄ B⁻ᵀ V u − A_f f = −S̄ b − S̄ B⁻ᵀ δc.
            set_zero(ne_a, 6, n);
            set_zero_v(ne_b, 6);
            ne_a.columns_mut(0, nu).copy_from(&btv.rows(0, 6));
            for r in 0..6 {
                for c in 0..nf {
                    ne_a[(r, nu + c)] = -af[(r, c)];
                }
                ne_b[r] = -inp.b[r] - btdc[r];
            }
        } else {
            let qf = self.qr_f.as_mut().unwrap();
            let mut kk = DMatrix::zeros(0, 0);
            qf.kernel(&mut kk);
            self.f.columns_mut(nu, npsi).copy_from(&kk);
            let mut rhs = [0.0; 6];
            let mut sol = vec![0.0; nf];
            for c in 0..nu {
                for r in 0..6 {
                    rhs[r] = btv[(r, c)];
                }
                qf.min_norm_solve(&rhs, &mut sol);
                for r in 0..nf {
                    self.f[(r, c)] = sol[r];
                }
            }
            for r in 0..6 {
                rhs[r] = btdc[r] + inp.b[r];
            }
            qf.min_norm_solve(&rhs, &mut sol);
            self.f0.copy_from_slice(&sol);
            ne_a.resize_mut(0, n, 0.0);
            ne_b.resize_vertically_mut(0, 0.0);
        }
        // τ = S B⁻ᵀ(δc + V u) + S b − S J_fᵀ f.
        let sjft = inp.jf.columns(6, na).transpose(); // na × nf
        set_zero(&mut self.t, na, n);
        self.t.columns_mut(0, nu).copy_from(&btv.rows(6, na));
        self.t -= &sjft * &self.f;
        self.t0 = btdc.rows(6, na) + inp.b.rows(6, na) - &sjft * &self.f0;
        Ok(())
    }
}
