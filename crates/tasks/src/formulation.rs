//! The formulations: how task rows over `q̈`, `τ` and `f` become HQP levels over the decision
//! vector. Three variants, same task API:
//!
//! * [`Formulation::Full`] — the problem (3.34) over `(q̈, τ, f)`: dynamics (3.23)
//!   `M q̈ − Sᵀτ − J_fᵀ f = −b`, contact accelerations (3.3) `C q̈ = −d`, force rows (3.4). `τ`
//!   appears in (3.23) through `Sᵀ` only, so its actuated rows define it,
//!   `τ = S (M q̈ + b − J_fᵀ f)`, and the decision vector is `x = (q̈, f)`: the top level keeps
//!   the free-flyer rows `S̄ (M q̈ − J_fᵀ f) = −S̄ b` (the Newton–Euler equations of (3.40) in
//!   the joint accelerations) and the contact rows, and a torque row becomes a row over
//!   `(q̈, f)` through `T = S [M, −J_fᵀ]`, `t0 = S b`. Same feasible set and optimum as with `τ`
//!   among the variables, up to the tie-break of what the hierarchy leaves free (the minimum
//!   norm is then taken over `(q̈, f)`).
//! * [`Formulation::Reduced`] — Mansard's decoupled `x = (u, ψ)` (§3.3.4, (3.38)–(3.45)), with `M⁻¹ = B Bᵀ`
//!   from rbd's LTDL (`B` **lower** triangular, so the first form of (3.41) is used):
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
//!
//! ## What the controller asks of the formulation, each tick
//!
//! 1. `Formulator::build`: the maps `x → (q̈, τ, f)` from the tick's rigid-body terms and
//!    contact rows;
//! 2. `Formulator::write_top_level`: the top level of the hierarchy, which the formulation
//!    owns (its dynamics and contact rows, then the contacts' force rows); the task levels are
//!    the task rows sent through the maps (`Formulator::motion_map` and the others);
//! 3. after the solve, `Formulator::evaluate`: `x` decoded into `(q̈, τ, f)`.
//!
//! ## Structure used (per tick, allocation-free once sized)
//!
//! * A contact row is a frame-Jacobian row: nonzero only on the frame's support joints (an
//!   ancestor-closed dof set). `Bᵀ = D^{-½} L⁻ᵀ` keeps that support, so in `Gᵀ = Bᵀ Cᵀ` (one block
//!   tree op on the packed factor [`osid_rbd::ltdl::LtdlPacked`], skipping zero rows) every dof `j`
//!   outside the union `S` of the supports (the upper body when only the feet touch) has an
//!   exactly zero column in `G`: `e_j ∈ ker G`. Hence `V = [E_Z, V_S]` with `Z` the zero columns
//!   and `V_S` the kernel of the `|S| × mc` block, from a QR of that block only (same span and
//!   orthonormality as the QR of the whole `Gᵀ`).
//! * `B e_j` (`j ∈ Z`) costs only the subtree of `j`; `B V_S` goes through the tree as one block;
//!   `S̄ B⁻ᵀ V` and `S̄ B⁻ᵀ δ_c` come from the first six rows of `B⁻ᵀ`.
//! * `F = [F_u, K] = Q [[Y, 0], [0, I]]` (`Q` of the QR of `A_fᵀ`, `Y = R⁻ᵀ Πᵀ S̄ B⁻ᵀ V`): one pass
//!   of the six reflectors over the row-major block, no explicit `nf × nf` `Q`.
//! * `τ` is evaluated from `x` by (3.45) directly; the dense torque map `T` is formed only when a
//!   torque task needs it.
use crate::contact_rows::ContactRows;
use crate::error::TaskError;
use crate::qr::KernelQr;
use osid_hqp::kernels::portable::{axpy, axpy_lanes, dot, dot_lanes};
use osid_hqp::multiversion;
use crate::task::Space;
use nalgebra::{DMatrix, DVector};
use osid_hqp::LevelMut;
use osid_rbd::ltdl::LtdlPacked;

/// Which decision vector the controller solves for (serde and [`std::fmt::Display`]: `full`,
/// `reduced`, `reduced_explicit_force`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    Full,
    #[default]
    Reduced,
    ReducedExplicitForce,
}

/// The serde name (`full`, `reduced`, `reduced_explicit_force`): the one place the spellings live.
impl std::fmt::Display for Formulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        serde::Serialize::serialize(self, f)
    }
}

impl std::str::FromStr for Formulation {
    type Err = TaskError;
    fn from_str(s: &str) -> Result<Self, TaskError> {
        use serde::de::IntoDeserializer;
        let de: serde::de::value::StrDeserializer<'_, serde::de::value::Error> = s.into_deserializer();
        serde::Deserialize::deserialize(de).map_err(|_| TaskError::InvalidTask {
            task: "formulation".into(),
            reason: format!("unknown formulation '{s}' (full, reduced, reduced_explicit_force)"),
        })
    }
}

/// The per-tick linear maps from the decision vector `x` to `q̈`, `τ` and `f`, dense:
/// `q̈ = Q x + q0`, `τ = T x + t0`, `f = F x + f0` (see [`crate::Controller::last_maps`]; the
/// controller itself works on their structured factors).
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

/// How a task space `y` (q̈, τ or f) depends on `x`: `y = M x + y0`.
pub(crate) enum RowMap<'a> {
    /// `y = x[off .. off + dim]`.
    Select(usize),
    /// `M` row-major (`dim × width`; columns `width..n` of `M` are zero), `y0`, and `max |M|`.
    Dense { m: &'a [f64], width: usize, y0: &'a [f64], scale: f64 },
}

impl RowMap<'_> {
    /// Writes `out = Σ_c w_c M[c, :]` (all `n` entries) for the nonzeros `(c, w_c)` of a row over
    /// `y`; returns the shift `Σ_c w_c y0[c]` and `‖out‖²`.
    #[inline]
    pub(crate) fn write_row(&self, nz: &[(usize, f64)], out: &mut [f64]) -> (f64, f64) {
        write_row_mv(self, nz, out)
    }

    /// [`write_row`](Self::write_row)'s body, compiled whole for each SIMD path (no call per
    /// axpy / dot; portable kernels, so every path gives the same bits).
    #[inline(always)]
    fn write_row_kernel(&self, nz: &[(usize, f64)], out: &mut [f64]) -> (f64, f64) {
        match *self {
            RowMap::Select(off) => {
                out.fill(0.0);
                let mut n2 = 0.0;
                for &(c, w) in nz {
                    out[off + c] = w;
                    n2 += w * w;
                }
                (0.0, n2)
            }
            RowMap::Dense { m, width, y0, .. } => {
                let (dst, rest) = out.split_at_mut(width);
                rest.fill(0.0);
                let Some((&(c0, w0), tail)) = nz.split_first() else {
                    dst.fill(0.0);
                    return (0.0, 0.0);
                };
                let mut shift = w0 * y0[c0];
                for (d, v) in dst.iter_mut().zip(&m[c0 * width..(c0 + 1) * width]) {
                    *d = w0 * v;
                }
                for &(c, w) in tail {
                    shift += w * y0[c];
                    axpy_lanes(w, &m[c * width..(c + 1) * width], dst);
                }
                (shift, dot_lanes(dst, dst))
            }
        }
    }
    /// `max |M|` (1 for a selection).
    pub(crate) fn scale(&self) -> f64 {
        match *self {
            RowMap::Select(_) => 1.0,
            RowMap::Dense { scale, .. } => scale,
        }
    }
}

multiversion!(fn write_row_mv(map: &RowMap<'_>, nz: &[(usize, f64)], out: &mut [f64]) -> (f64, f64) = RowMap::write_row_kernel);

/// `max |x_i|` (four independent running maxima, so the loop vectorizes; NaN-free input).
fn amax(x: &[f64]) -> f64 {
    let mut m = [0.0f64; 4];
    let mut c = x.chunks_exact(4);
    for q in &mut c {
        for l in 0..4 {
            let a = q[l].abs();
            m[l] = if a > m[l] { a } else { m[l] };
        }
    }
    let mut r = m[0].max(m[1]).max(m[2].max(m[3]));
    for v in c.remainder() {
        r = r.max(v.abs());
    }
    r
}

/// Row `i`'s bounds of a level: `lo ≤ a_i x ≤ hi`.
pub(crate) fn set_bounds(lvl: &mut LevelMut<'_>, i: usize, lo: f64, hi: f64) {
    let (l, h) = lvl.bounds_mut();
    l[i] = lo;
    h[i] = hi;
}

/// The per-tick structured factors of the maps and their workspace (allocation-free once the
/// contact set is sized).
#[derive(Clone, Debug)]
pub(crate) struct Formulator {
    pub kind: Formulation,
    pub nv: usize,
    pub na: usize,
    pub nf: usize,
    pub n: usize,
    pub nu: usize,
    pub npsi: usize,
    pub rank_g: usize,
    pub rank_af: usize,
    /// `Gᵀ` (nv × mc, column-major: column r = `Bᵀ C[r, :]ᵀ`).
    gt: Vec<f64>,
    /// Zero columns of `G` (their unit vectors are the first `|Z|` columns of `V`) and the rest.
    z: Vec<usize>,
    s: Vec<usize>,
    /// `Gᵀ` restricted to the rows `S` (|S| × mc) and its QR.
    gts: Vec<f64>,
    qr_g: KernelQr,
    /// `V_S`: |S| × (|S| − rank G), row-major.
    vs: Vec<f64>,
    negd: Vec<f64>,
    dcs: Vec<f64>,
    /// `δ_c` (nv) and `q0 = B δ_c`.
    pub dc: Vec<f64>,
    pub q0: Vec<f64>,
    /// `B V`, row-major nv × nu, and `max |B V|`.
    pub bv: Vec<f64>,
    pub bv_scale: f64,
    /// `S̄ B⁻ᵀ V` (6 × nu, column-major) and `S̄ B⁻ᵀ δ_c`; `W = S̄ B⁻ᵀ` (6 × nv, row-major).
    p: Vec<f64>,
    w: Vec<f64>,
    pdc: [f64; 6],
    qr_f: KernelQr,
    /// Row buffer of the block reflector products.
    wbuf: Vec<f64>,
    /// Reduced: `F` row-major (nf × n), `f0`, `max |F|`.
    pub fm: Vec<f64>,
    pub f0: Vec<f64>,
    pub f_scale: f64,
    /// Torque map `T` row-major (na × n), `t0`, `max |T|`; valid when `t_built`.
    pub tm: Vec<f64>,
    pub t0: Vec<f64>,
    pub t_scale: f64,
    t_built: bool,
    /// Explicit-force top rows (3.40): `ne_a` row-major 6 × n, `ne_b`.
    pub ne_a: Vec<f64>,
    pub ne_b: [f64; 6],
    /// `L`, `√D` packed by rows for the tree products.
    lp: LtdlPacked,
    col: Vec<f64>,
    col2: Vec<f64>,
}

impl Default for Formulator {
    fn default() -> Self {
        Formulator {
            kind: Formulation::Reduced,
            nv: 0,
            na: 0,
            nf: 0,
            n: 0,
            nu: 0,
            npsi: 0,
            rank_g: 0,
            rank_af: 0,
            gt: vec![],
            z: vec![],
            s: vec![],
            gts: vec![],
            qr_g: KernelQr::new(0, 0),
            vs: vec![],
            negd: vec![],
            dcs: vec![],
            dc: vec![],
            q0: vec![],
            bv: vec![],
            bv_scale: 0.0,
            p: vec![],
            w: vec![],
            pdc: [0.0; 6],
            qr_f: KernelQr::new(0, 0),
            wbuf: vec![],
            fm: vec![],
            f0: vec![],
            f_scale: 0.0,
            tm: vec![],
            t0: vec![],
            t_scale: 0.0,
            t_built: false,
            ne_a: vec![],
            ne_b: [0.0; 6],
            lp: LtdlPacked::default(),
            col: vec![],
            col2: vec![],
        }
    }
}

impl Formulator {
    /// Builds this tick's factors for `kind`.
    pub fn build(&mut self, kind: Formulation, inp: &MapInputs<'_>) -> Result<(), TaskError> {
        let m = inp.model;
        let nv = m.nv;
        let nf = inp.jf.nrows();
        self.kind = kind;
        self.nv = nv;
        self.nf = nf;
        self.t_built = false;
        if kind == Formulation::Full {
            self.na = m.n_actuated();
            self.n = nv + nf;
            self.nu = 0;
            self.npsi = 0;
            self.rank_g = 0;
            self.rank_af = 0;
            return Ok(());
        }
        if !m.has_free_flyer {
            return Err(TaskError::InvalidTask { task: "formulation".into(), reason: "the reduced formulations need a free-flyer model".into() });
        }
        self.na = nv - 6;
        if self.lp.nv() != nv {
            self.lp = LtdlPacked::new(m);
        }
        self.lp.update(m, inp.data)?;
        self.build_motion(inp)?;
        self.build_forces(inp, kind == Formulation::ReducedExplicitForce)
    }

    /// `V`, `δ_c`, `B V`, `B δ_c`, `S̄ B⁻ᵀ V`, `S̄ B⁻ᵀ δ_c` (3.42).
    fn build_motion(&mut self, inp: &MapInputs<'_>) -> Result<(), TaskError> {
        self.contact_kernel(inp)?;
        self.contact_particular(inp)?;
        self.kernel_image()?;
        self.newton_euler_motion()
    }

    /// `V = [E_Z, V_S] = ker G`, `G = C B`: the zero columns `Z` of `G`, then the kernel of the
    /// `|S| × mc` block from a QR of `G_Sᵀ`.
    fn contact_kernel(&mut self, inp: &MapInputs<'_>) -> Result<(), TaskError> {
        let nv = inp.model.nv;
        let mc = inp.c.nrows();
        // Gᵀ = Bᵀ Cᵀ as one block tree op on the row-major Cᵀ (= C's column-major storage).
        self.gt.clear();
        self.gt.extend_from_slice(inp.c.as_slice());
        self.lp.bt_mul_block(&mut self.gt, mc, 0, mc)?;
        // Z = exactly zero columns of G (zero rows of Gᵀ), S = the others.
        self.z.clear();
        self.s.clear();
        for k in 0..nv {
            if self.gt[k * mc..(k + 1) * mc].iter().all(|v| *v == 0.0) {
                self.z.push(k);
            } else {
                self.s.push(k);
            }
        }
        let ns = self.s.len();
        self.gts.resize(ns * mc, 0.0);
        for (i, &k) in self.s.iter().enumerate() {
            for r in 0..mc {
                self.gts[r * ns + i] = self.gt[k * mc + r];
            }
        }
        self.qr_g.factor_transposed(&self.gts, ns, mc, inp.rank_tol);
        let rank = self.qr_g.rank();
        self.rank_g = rank;
        let nk = ns - rank;
        self.nu = self.z.len() + nk;
        // V_S = Q [0; I] (row-major |S| × nk).
        self.vs.clear();
        self.vs.resize(ns * nk, 0.0);
        for l in 0..nk {
            self.vs[(rank + l) * nk + l] = 1.0;
        }
        self.qr_g.q_mul_rows(&mut self.vs, nk, &mut self.wbuf);
        Ok(())
    }

    /// `δ_c = −G⁺ d` (supported on `S`) and `q0 = B δ_c`.
    fn contact_particular(&mut self, inp: &MapInputs<'_>) -> Result<(), TaskError> {
        let nv = inp.model.nv;
        let mc = inp.c.nrows();
        let ns = self.s.len();
        self.negd.clear();
        self.negd.extend(inp.d.iter().map(|x| -x));
        self.dcs.resize(ns, 0.0);
        self.dcs.fill(0.0);
        if mc > 0 {
            self.qr_g.min_norm_solve(&self.negd, &mut self.dcs);
        }
        self.dc.resize(nv, 0.0);
        self.dc.fill(0.0);
        for (i, &k) in self.s.iter().enumerate() {
            self.dc[k] = self.dcs[i];
        }
        self.q0.clear();
        self.q0.extend_from_slice(&self.dc);
        let start = self.q0.iter().position(|x| *x != 0.0).unwrap_or(nv);
        self.lp.b_mul_from(&mut self.q0, start)?;
        Ok(())
    }

    /// `B V`, row-major: a unit column `e_j` (`j ∈ Z`) maps to `B e_j` on the subtree of `j`; the
    /// `V_S` columns go through the tree as one block.
    fn kernel_image(&mut self) -> Result<(), TaskError> {
        let (nv, nu) = (self.nv, self.nu);
        let nz = self.z.len();
        let nk = nu - nz;
        self.bv.clear();
        self.bv.resize(nv * nu, 0.0);
        self.col.resize(nv, 0.0);
        for (c, &j) in self.z.iter().enumerate() {
            self.col.fill(0.0);
            self.col[j] = 1.0;
            self.lp.b_mul_from(&mut self.col, j)?;
            for k in j..nv {
                self.bv[k * nu + c] = self.col[k];
            }
        }
        for (i, &k) in self.s.iter().enumerate() {
            self.bv[k * nu + nz..(k + 1) * nu].copy_from_slice(&self.vs[i * nk..(i + 1) * nk]);
        }
        self.lp.b_mul_block(&mut self.bv, nu, nz, nk)?;
        self.bv_scale = amax(&self.bv);
        Ok(())
    }

    /// `S̄ B⁻ᵀ V` and `S̄ B⁻ᵀ δ_c` from the first six rows `W` of `B⁻ᵀ`.
    fn newton_euler_motion(&mut self) -> Result<(), TaskError> {
        let (nv, nu) = (self.nv, self.nu);
        let nz = self.z.len();
        let nk = nu - nz;
        self.w.resize(6 * nv, 0.0);
        self.lp.b_inv_t_top_rows(6, &mut self.w)?;
        self.p.resize(6 * nu, 0.0);
        for (c, &j) in self.z.iter().enumerate() {
            for r in 0..6 {
                self.p[c * 6 + r] = self.w[r * nv + j];
            }
        }
        for l in 0..nk {
            for r in 0..6 {
                let wr = &self.w[r * nv..(r + 1) * nv];
                self.p[(nz + l) * 6 + r] = self.s.iter().enumerate().map(|(i, &k)| wr[k] * self.vs[i * nk + l]).sum();
            }
        }
        for r in 0..6 {
            let wr = &self.w[r * nv..(r + 1) * nv];
            self.pdc[r] = self.s.iter().zip(&self.dcs).map(|(&k, v)| wr[k] * v).sum();
        }
        Ok(())
    }

    /// `F`, `f0` (reduced) or the Newton–Euler rows (explicit).
    fn build_forces(&mut self, inp: &MapInputs<'_>, explicit: bool) -> Result<(), TaskError> {
        let nf = self.nf;
        let nu = self.nu;
        // A_fᵀ = J_f[:, 0..6] (nf × 6, column-major slice of J_f).
        let af_t = &inp.jf.as_slice()[..6 * nf];
        if explicit {
            self.rank_af = 0;
            self.npsi = nf;
            let n = nu + nf;
            self.n = n;
            self.ne_a.resize(6 * n, 0.0);
            for r in 0..6 {
                let row = &mut self.ne_a[r * n..(r + 1) * n];
                for c in 0..nu {
                    row[c] = self.p[c * 6 + r];
                }
                for c in 0..nf {
                    row[nu + c] = -af_t[r * nf + c];
                }
                self.ne_b[r] = -inp.b[r] - self.pdc[r];
            }
            return Ok(());
        }
        self.qr_f.factor_transposed(af_t, nf, 6, inp.rank_tol);
        self.rank_af = self.qr_f.rank();
        if self.rank_af < 6 {
            return Err(TaskError::RankDeficientContacts { rank: self.rank_af });
        }
        let npsi = nf - 6;
        self.npsi = npsi;
        let n = nu + npsi;
        self.n = n;
        // F = [F_u, K] = Q [[Y, 0], [0, I]] with F_u = A_f⁺ S̄B⁻ᵀV = Q₁ Y, Y = R⁻ᵀ Πᵀ S̄B⁻ᵀV, and
        // K = Q[:, 6..]: one pass of the six reflectors over the row-major block.
        self.fm.clear();
        self.fm.resize(nf * n, 0.0);
        let mut y = [0.0; 6];
        for c in 0..nu {
            self.qr_f.min_norm_coords(&self.p[c * 6..c * 6 + 6], &mut y);
            for (l, yl) in y.iter().enumerate() {
                self.fm[l * n + c] = *yl;
            }
        }
        for j in 0..npsi {
            self.fm[(6 + j) * n + nu + j] = 1.0;
        }
        self.qr_f.q_mul_rows(&mut self.fm, n, &mut self.wbuf);
        let mut rhs = [0.0; 6];
        for r in 0..6 {
            rhs[r] = self.pdc[r] + inp.b[r];
        }
        self.qr_f.min_norm_coords(&rhs, &mut y);
        self.f0.clear();
        self.f0.resize(nf, 0.0);
        self.f0[..6].copy_from_slice(&y);
        self.qr_f.q_mul(&mut self.f0);
        self.f_scale = amax(&self.fm);
        Ok(())
    }

    /// `V x_u` added into `y` (nv).
    fn add_v_times(&self, u: &[f64], y: &mut [f64]) {
        let nz = self.z.len();
        for (c, &j) in self.z.iter().enumerate() {
            y[j] += u[c];
        }
        let nk = self.nu - nz;
        for (i, &k) in self.s.iter().enumerate() {
            y[k] += dot(&self.vs[i * nk..(i + 1) * nk], &u[nz..self.nu]);
        }
    }

    /// The dense torque map `T` (row-major na × n) and `t0`, for torque tasks.
    pub fn ensure_torque_map(&mut self, inp: &MapInputs<'_>) -> Result<(), TaskError> {
        if self.t_built {
            return Ok(());
        }
        if self.kind == Formulation::Full {
            self.full_torque_map(inp);
            return Ok(());
        }
        let (nv, na, nf, n, nu) = (self.nv, self.na, self.nf, self.n, self.nu);
        self.tm.resize(na * n, 0.0);
        self.tm.fill(0.0);
        let mut col = std::mem::take(&mut self.col);
        col.resize(nv, 0.0);
        let mut unit = std::mem::take(&mut self.col2);
        unit.resize(nu.max(1), 0.0);
        // S B⁻ᵀ V, column by column.
        for c in 0..nu {
            col.fill(0.0);
            unit.fill(0.0);
            unit[c] = 1.0;
            self.add_v_times(&unit[..nu], &mut col);
            self.lp.b_inv_t_mul(&mut col)?;
            for j in 0..na {
                self.tm[j * n + c] = col[6 + j];
            }
        }
        // − S J_fᵀ F, over the nonzeros of J_f's actuated columns.
        let explicit = self.kind == Formulation::ReducedExplicitForce;
        for k in 6..nv {
            let jcol = &inp.jf.as_slice()[k * nf..(k + 1) * nf];
            let trow = &mut self.tm[(k - 6) * n..(k - 5) * n];
            for (c, &w) in jcol.iter().enumerate() {
                if w == 0.0 {
                    continue;
                }
                if explicit {
                    trow[nu + c] -= w;
                } else {
                    axpy(-w, &self.fm[c * n..(c + 1) * n], trow);
                }
            }
        }
        // t0 = S B⁻ᵀ δ_c + S b − S J_fᵀ f0.
        col.copy_from_slice(&self.dc);
        self.lp.b_inv_t_mul(&mut col)?;
        self.t0.resize(na, 0.0);
        for j in 0..na {
            let mut t = col[6 + j] + inp.b[6 + j];
            if !explicit {
                t -= dot(&inp.jf.as_slice()[(6 + j) * nf..(7 + j) * nf], &self.f0);
            }
            self.t0[j] = t;
        }
        self.t_scale = amax(&self.tm);
        self.col = col;
        self.col2 = unit;
        self.t_built = true;
        Ok(())
    }

    /// Full formulation: `T = S [M, −J_fᵀ]`, `t0 = S b` (the actuated rows of (3.23)).
    fn full_torque_map(&mut self, inp: &MapInputs<'_>) {
        let (nv, na, nf, n) = (self.nv, self.na, self.nf, self.n);
        let m = inp.data.M.as_slice();
        self.tm.resize(na * n, 0.0);
        self.t0.resize(na, 0.0);
        for j in 0..na {
            let k = nv - na + j;
            let row = &mut self.tm[j * n..(j + 1) * n];
            // M is stored whole and symmetric: its column k is its row k.
            row[..nv].copy_from_slice(&m[k * nv..(k + 1) * nv]);
            for (x, y) in row[nv..].iter_mut().zip(&inp.jf.as_slice()[k * nf..(k + 1) * nf]) {
                *x = -y;
            }
            self.t0[j] = inp.b[k];
        }
        self.t_scale = amax(&self.tm);
        self.t_built = true;
    }

    pub fn motion_map(&self) -> RowMap<'_> {
        match self.kind {
            Formulation::Full => RowMap::Select(0),
            _ => RowMap::Dense { m: &self.bv, width: self.nu, y0: &self.q0, scale: self.bv_scale },
        }
    }
    pub fn force_map(&self) -> RowMap<'_> {
        match self.kind {
            Formulation::Full => RowMap::Select(self.nv),
            Formulation::ReducedExplicitForce => RowMap::Select(self.nu),
            Formulation::Reduced => RowMap::Dense { m: &self.fm, width: self.n, y0: &self.f0, scale: self.f_scale },
        }
    }
    /// The map of a task space (call [`ensure_torque_map`](Self::ensure_torque_map) first for
    /// torque rows in the reduced forms).
    pub fn row_map(&self, space: Space) -> RowMap<'_> {
        match space {
            Space::Motion => self.motion_map(),
            Space::Torque => self.torque_map(),
            Space::Force => self.force_map(),
        }
    }
    /// Call [`ensure_torque_map`](Self::ensure_torque_map) first.
    pub fn torque_map(&self) -> RowMap<'_> {
        debug_assert!(self.t_built);
        RowMap::Dense { m: &self.tm, width: self.n, y0: &self.t0, scale: self.t_scale }
    }

    // ------------------------------------------------------------------ the top level

    /// Rows of the top level for `mc` contact motion rows and `force_rows` contact force rows.
    pub fn top_level_rows(&self, mc: usize, force_rows: usize) -> usize {
        (match self.kind {
            Formulation::Full => self.nv - self.na + mc,
            Formulation::ReducedExplicitForce => 6,
            Formulation::Reduced => 0,
        }) + force_rows
    }

    /// Writes the top level (level 0 of the hierarchy): the formulation's dynamics and contact
    /// rows — (3.23) and (3.3) for the full formulation, the Newton–Euler rows (3.40) for the
    /// explicit-force one, none for the reduced one (3.44), where they hold by construction —
    /// then the force rows of `contacts`, in contact order. Returns the number of rows written.
    pub fn write_top_level<'r>(&self, inp: &MapInputs<'_>, contacts: impl Iterator<Item = &'r ContactRows>, nz: &mut Vec<(usize, f64)>, lvl: &mut LevelMut<'_>) -> usize {
        let i = match self.kind {
            Formulation::Full => self.write_dynamics_rows(inp, lvl),
            Formulation::ReducedExplicitForce => self.write_newton_euler_rows(lvl),
            Formulation::Reduced => 0,
        };
        self.write_force_rows(contacts, nz, lvl, i)
    }

    /// Full formulation: the unactuated rows of the dynamics (3.23), `S̄ (M q̈ − J_fᵀ f) = −S̄ b`
    /// (its actuated rows define `τ`), and the contact accelerations `C q̈ = −d` (3.3), from
    /// row 0.
    fn write_dynamics_rows(&self, inp: &MapInputs<'_>, lvl: &mut LevelMut<'_>) -> usize {
        let (nv, na, nf) = (self.nv, self.na, self.nf);
        let mc = inp.c.nrows();
        let mut i = 0;
        for r in 0..nv - na {
            let row = lvl.row_mut(i);
            // M is stored whole and symmetric: its column r is its row r.
            row[..nv].copy_from_slice(&inp.data.M.as_slice()[r * nv..(r + 1) * nv]);
            for (x, y) in row[nv..].iter_mut().zip(&inp.jf.as_slice()[r * nf..(r + 1) * nf]) {
                *x = -y;
            }
            set_bounds(lvl, i, -inp.b[r], -inp.b[r]);
            i += 1;
        }
        for r in 0..mc {
            let row = lvl.row_mut(i);
            for (x, col) in row[..nv].iter_mut().zip(inp.c.as_slice().chunks_exact(mc)) {
                *x = col[r];
            }
            row[nv..].fill(0.0);
            set_bounds(lvl, i, -inp.d[r], -inp.d[r]);
            i += 1;
        }
        i
    }

    /// Explicit-force formulation: the Newton–Euler rows (3.40), from row 0.
    fn write_newton_euler_rows(&self, lvl: &mut LevelMut<'_>) -> usize {
        let n = self.n;
        for r in 0..6 {
            lvl.row_mut(r).copy_from_slice(&self.ne_a[r * n..(r + 1) * n]);
            set_bounds(lvl, r, self.ne_b[r], self.ne_b[r]);
        }
        6
    }

    /// The contacts' force rows `A_f,c f ∈ [lo, hi]` (3.4) with `f = F x + f0`, from row `i`; a
    /// row the force map sends to (numerically) zero is exactly zero. Returns the next row.
    fn write_force_rows<'r>(&self, contacts: impl Iterator<Item = &'r ContactRows>, nz: &mut Vec<(usize, f64)>, lvl: &mut LevelMut<'_>, mut i: usize) -> usize {
        let fmap = self.force_map();
        let fscale = fmap.scale().max(1e-300);
        let mut off = 0;
        for r in contacts {
            let k3 = r.jf.nrows();
            for ir in 0..r.af.nrows() {
                nz.clear();
                for c in 0..k3 {
                    let w = r.af[(ir, c)];
                    if w != 0.0 {
                        nz.push((off + c, w));
                    }
                }
                let row = lvl.row_mut(i);
                let (shift, n2) = fmap.write_row(nz, row);
                if n2.sqrt() <= 1e-10 * fscale {
                    row.fill(0.0);
                }
                set_bounds(lvl, i, r.lo[ir] - shift, r.hi[ir] - shift);
                i += 1;
            }
            off += k3;
        }
        i
    }

    // ------------------------------------------------------------------ decoding

    /// `q̈`, `τ`, `f` at the solution `x`.
    pub fn evaluate(&mut self, inp: &MapInputs<'_>, x: &[f64], qdd: &mut [f64], tau: &mut [f64], f: &mut [f64]) -> Result<(), TaskError> {
        let (nv, na, nf, n, nu) = (self.nv, self.na, self.nf, self.n, self.nu);
        debug_assert_eq!(x.len(), n);
        if self.kind == Formulation::Full {
            // τ = S (M q̈ + b − J_fᵀ f), the actuated rows of (3.23).
            qdd.copy_from_slice(&x[..nv]);
            f.copy_from_slice(&x[nv..]);
            let m = inp.data.M.as_slice();
            for j in 0..na {
                let k = nv - na + j;
                tau[j] = dot(&m[k * nv..(k + 1) * nv], qdd) + inp.b[k] - dot(&inp.jf.as_slice()[k * nf..(k + 1) * nf], f);
            }
            return Ok(());
        }
        let u = &x[..nu];
        for k in 0..nv {
            qdd[k] = self.q0[k] + dot(&self.bv[k * nu..(k + 1) * nu], u);
        }
        if self.kind == Formulation::ReducedExplicitForce {
            f.copy_from_slice(&x[nu..]);
        } else {
            for c in 0..nf {
                f[c] = self.f0[c] + dot(&self.fm[c * n..(c + 1) * n], x);
            }
        }
        // (3.45): τ = S B⁻ᵀ (δ_c + V u) + S b − S J_fᵀ f.
        let mut y = std::mem::take(&mut self.col);
        y.clear();
        y.extend_from_slice(&self.dc);
        self.add_v_times(u, &mut y);
        self.lp.b_inv_t_mul(&mut y)?;
        for j in 0..na {
            tau[j] = y[6 + j] + inp.b[6 + j] - dot(&inp.jf.as_slice()[(6 + j) * nf..(7 + j) * nf], f);
        }
        self.col = y;
        Ok(())
    }

    /// The coordinates `x` of a physical solution `(q̈, τ, f)` in this tick's variables: the
    /// inverse of [`evaluate`](Self::evaluate) on its range, a least-squares projection off it.
    ///
    /// * full: `x = (q̈, f)` (`τ` follows from them);
    /// * reduced (3.41–3.42): `u = Vᵀ B⁻¹ q̈` (`B⁻¹ q̈ = δ_c + V u` with `δ_c ⟂ ker G`) and
    ///   `ψ = Kᵀ f` (`K = Q[:, 6..]` is orthogonal to `F_u` and `f₀`, both in `range A_fᵀ`);
    /// * explicit force: `x = (Vᵀ B⁻¹ q̈, f)`.
    ///
    /// `V` and `K` come from QRs recomputed each tick, whose bases turn (and flip sign) as the
    /// state moves although their spans change little: the previous tick's `x` is then a poor
    /// warm start, its `(q̈, f)` mapped by this function a good one.
    pub fn coordinates(&mut self, inp: &MapInputs<'_>, qdd: &[f64], tau: &[f64], f: &[f64], x: &mut [f64]) -> Result<(), TaskError> {
        let (nv, na, nf, n, nu) = (self.nv, self.na, self.nf, self.n, self.nu);
        debug_assert!(qdd.len() == nv && tau.len() == na && f.len() == nf && x.len() == n);
        if self.kind == Formulation::Full {
            x[..nv].copy_from_slice(qdd);
            x[nv..].copy_from_slice(f);
            return Ok(());
        }
        let mut y = std::mem::take(&mut self.col);
        y.clear();
        y.extend_from_slice(qdd);
        osid_rbd::ltdl::b_inv_mul(inp.model, inp.data, &mut y)?;
        let nz = self.z.len();
        for (c, &j) in self.z.iter().enumerate() {
            x[c] = y[j];
        }
        let nk = nu - nz;
        x[nz..nu].fill(0.0);
        for (i, &k) in self.s.iter().enumerate() {
            axpy(y[k], &self.vs[i * nk..(i + 1) * nk], &mut x[nz..nu]);
        }
        self.col = y;
        if self.kind == Formulation::ReducedExplicitForce {
            x[nu..].copy_from_slice(f);
        } else {
            let mut g = std::mem::take(&mut self.col2);
            g.clear();
            g.extend_from_slice(f);
            self.qr_f.qt_mul(&mut g);
            x[nu..].copy_from_slice(&g[6..]);
            self.col2 = g;
        }
        Ok(())
    }

    /// The dense maps (allocates; for inspection and tests).
    pub fn dense_maps(&mut self, inp: &MapInputs<'_>) -> Result<Maps, TaskError> {
        self.ensure_torque_map(inp)?;
        let (nv, na, nf, n, nu) = (self.nv, self.na, self.nf, self.n, self.nu);
        let mut mp = Maps { n, nu, npsi: self.npsi, rank_g: self.rank_g, rank_af: self.rank_af, ..Default::default() };
        mp.q = DMatrix::zeros(nv, n);
        mp.t = DMatrix::zeros(na, n);
        mp.f = DMatrix::zeros(nf, n);
        mp.q0 = DVector::zeros(nv);
        mp.t0 = DVector::zeros(na);
        mp.f0 = DVector::zeros(nf);
        let fill = |dst: &mut DMatrix<f64>, map: RowMap<'_>, dst0: &mut DVector<f64>| {
            let mut row = vec![0.0; n];
            for i in 0..dst.nrows() {
                dst0[i] = map.write_row(&[(i, 1.0)], &mut row).0;
                for (c, v) in row.iter().enumerate() {
                    dst[(i, c)] = *v;
                }
            }
        };
        fill(&mut mp.q, self.motion_map(), &mut mp.q0);
        fill(&mut mp.t, self.torque_map(), &mut mp.t0);
        fill(&mut mp.f, self.force_map(), &mut mp.f0);
        Ok(mp)
    }
}
