//! Energy and momentum along simulated motions: `(q, v)` integrated with a 4th-order
//! Runge–Kutta–Munthe-Kaas scheme on the configuration Lie group (stages composed with
//! `integrate`, the free-flyer's SE(3) increment corrected by `dexp⁻¹` up to the third term), the
//! acceleration from `aba`.
//!
//! * Torque-driven free flight with gravity, `τ(t)` smooth sinusoids on the actuated joints and
//!   zero on the free-flyer, for 1 s at `DT = 1e-3`:
//!   - pointwise identity at every sample: `d/dt (K + U) = vᵀ τ`, the derivative taken along the
//!     exact phase-space direction `(v, ABA(q, v, τ))` by a central difference with step 1e-6
//!     (tolerance 1e-6 relative to `max(1, |vᵀτ|, ‖v‖‖τ‖)`);
//!   - along the integrated trajectory: `(E_{k+1} − E_{k−1}) / 2DT = vₖᵀ τₖ` (tolerance 1e-4
//!     relative to the trajectory's peak power: `O(DT²)` difference error plus the integrator's);
//!   - centroidal momentum: `ḣ_g = (m g, 0)` (internal torques and gravity have no moment about
//!     the CoM), pointwise as `A_g a + Ȧ_g v` (1e-9 relative to `m |g|`) and along the trajectory
//!     by differences (1e-5 relative).
//! * Torque-free flight without gravity (a model copy with `gravity = 0`): `K` and `h_g` are
//!   conserved over the second to 1e-9 relative (RKMK4 at this step conserves them to ~1e-12).
//! Fixed-base models only get the energy checks (the base reaction changes the momentum).
mod common;
use common::*;
use osid_rbd::*;

const DT: f64 = 1e-3;
const STEPS: usize = 1000;

/// `dexp⁻¹_{−u}(x)` on the free-flyer block (se(3), linear first), identity elsewhere: the
/// rate `u̇` of the local coordinate `u` with `q = q₀ ⊕ u`, for body velocity `x`.
fn dexpinv(m: &Model, u: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out = x.to_vec();
    if m.has_free_flyer {
        let uu = Motion::from_slice(&u[0..6]);
        let xx = Motion::from_slice(&x[0..6]);
        let c1 = uu.cross(&xx);
        let c2 = uu.cross(&c1);
        let y = m6(&xx);
        let (c1, c2) = (m6(&c1), m6(&c2));
        for k in 0..6 {
            out[k] = y[k] + 0.5 * c1[k] + c2[k] / 12.0;
        }
    }
    out
}

struct Sim<'a> {
    m: &'a Model,
    d: Data,
    amp: Vec<f64>,
    freq: Vec<f64>,
    phase: Vec<f64>,
}

impl Sim<'_> {
    fn tau(&self, t: f64) -> Vec<f64> {
        (0..self.m.nv).map(|k| self.amp[k] * (self.freq[k] * t + self.phase[k]).sin()).collect()
    }
    fn acc(&mut self, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
        let tau = self.tau(t);
        aba(self.m, &mut self.d, q, v, &tau, None).unwrap().to_vec()
    }
    fn step(&mut self, q: &[f64], v: &[f64], t: f64) -> (Vec<f64>, Vec<f64>) {
        let m = self.m;
        let zero = vec![0.0; m.nv];
        let k1u = dexpinv(m, &zero, v);
        let k1v = self.acc(q, v, t);
        let u2 = scaled(&k1u, DT / 2.0);
        let v2 = axpy(v, DT / 2.0, &k1v);
        let k2u = dexpinv(m, &u2, &v2);
        let k2v = self.acc(&integ(m, q, &u2), &v2, t + DT / 2.0);
        let u3 = scaled(&k2u, DT / 2.0);
        let v3 = axpy(v, DT / 2.0, &k2v);
        let k3u = dexpinv(m, &u3, &v3);
        let k3v = self.acc(&integ(m, q, &u3), &v3, t + DT / 2.0);
        let u4 = scaled(&k3u, DT);
        let v4 = axpy(v, DT, &k3v);
        let k4u = dexpinv(m, &u4, &v4);
        let k4v = self.acc(&integ(m, q, &u4), &v4, t + DT);
        let comb = |a: &[f64], b: &[f64], c: &[f64], e: &[f64]| -> Vec<f64> {
            (0..m.nv).map(|k| DT / 6.0 * (a[k] + 2.0 * b[k] + 2.0 * c[k] + e[k])).collect()
        };
        let u = comb(&k1u, &k2u, &k3u, &k4u);
        let dv = comb(&k1v, &k2v, &k3v, &k4v);
        (integ(m, q, &u), axpy(v, 1.0, &dv))
    }
    fn energy(&mut self, q: &[f64], v: &[f64]) -> f64 {
        kinetic_energy(self.m, &mut self.d, q, v).unwrap() + potential_energy(self.m, &mut self.d, q).unwrap()
    }
    fn momentum(&mut self, q: &[f64], v: &[f64]) -> [f64; 6] {
        f6(&centroidal_momentum_drift(self.m, &mut self.d, q, v).unwrap().0)
    }
}

/// Sinusoidal torques on the actuated dofs, amplitude `0.5 · M_kk(q₀)` rad/s² worth of
/// acceleration each, random frequencies in [2, 10] rad/s and phases.
fn sim<'a>(m: &'a Model, q0: &[f64], seed: u64, torques: bool) -> Sim<'a> {
    let mut d = m.create_data();
    let mm = crba(m, &mut d, q0).unwrap().clone();
    let mut r = rng(seed);
    let first = if m.has_free_flyer { 6 } else { 0 };
    let amp = (0..m.nv).map(|k| if k < first || !torques { 0.0 } else { 0.5 * mm[(k, k)] }).collect();
    let freq = (0..m.nv).map(|_| 2.0 + 8.0 * rand::Rng::random::<f64>(&mut r)).collect();
    let phase = (0..m.nv).map(|_| std::f64::consts::TAU * rand::Rng::random::<f64>(&mut r)).collect();
    Sim { m, d, amp, freq, phase }
}

#[test]
fn power_balance_in_torque_driven_flight() {
    for (name, m) in models() {
        let mut r = rng(30);
        let (mut q, mut v) = random_state(&m, &mut r, 0.5);
        let mut s = sim(&m, &q, 31, true);
        let mass = m.total_mass();
        let mg = m.gravity.linear * mass;
        let (mut es, mut ps, mut hs) = (vec![], vec![], vec![]);
        let h = 1e-6;
        for k in 0..=STEPS {
            let t = k as f64 * DT;
            let tau = s.tau(t);
            let a = s.acc(&q, &v, t);
            let p: f64 = v.iter().zip(&tau).map(|(a, b)| a * b).sum();
            // Pointwise: dE/dt along (v, a) by a central difference.
            let ep = s.energy(&integ(&m, &q, &scaled(&v, h)), &axpy(&v, h, &a));
            let em = s.energy(&integ(&m, &q, &scaled(&v, -h)), &axpy(&v, -h, &a));
            let de = (ep - em) / (2.0 * h);
            let scale = 1f64.max(p.abs()).max(norm(&v) * norm(&tau));
            assert!((de - p).abs() <= 1e-6 * scale, "{name} t={t}: dE/dt {de} vs vᵀτ {p} (scale {scale})");
            // Pointwise: ḣ_g = A_g a + Ȧ_g v = (m g, 0) with a free-flyer.
            if m.has_free_flyer {
                let (_, dh) = centroidal_momentum_drift(&m, &mut s.d, &q, &v).unwrap();
                let ag = s.d.Ag.clone();
                let hdot = &ag * dvec(&a) + dvec(&f6(&dh));
                let want = [mg.x, mg.y, mg.z, 0.0, 0.0, 0.0];
                assert_close(&format!("{name} t={t} ḣ_g"), hdot.as_slice(), &want, 1e-9);
                hs.push(s.momentum(&q, &v));
            }
            es.push(s.energy(&q, &v));
            ps.push(p);
            let (q1, v1) = s.step(&q, &v, t);
            q = q1;
            v = v1;
        }
        let pmax = ps.iter().fold(1.0f64, |a, b| a.max(b.abs()));
        let mut worst = 0.0f64;
        for k in 1..STEPS {
            let de = (es[k + 1] - es[k - 1]) / (2.0 * DT);
            worst = worst.max((de - ps[k]).abs() / pmax);
        }
        eprintln!("{name}: trajectory power balance error {worst:.3e} (peak power {pmax:.3e})");
        assert!(worst <= 1e-4, "{name}: trajectory power balance error {worst:.3e} (relative to peak power {pmax:.3e})");
        if m.has_free_flyer {
            let mut worst_h = 0.0f64;
            for k in 1..STEPS {
                let dh: Vec<f64> = (0..6).map(|i| (hs[k + 1][i] - hs[k - 1][i]) / (2.0 * DT)).collect();
                let want = [mg.x, mg.y, mg.z, 0.0, 0.0, 0.0];
                worst_h = worst_h.max(dist(&dh, &want) / norm(&want));
            }
            eprintln!("{name}: trajectory ḣ_g error {worst_h:.3e}");
            assert!(worst_h <= 1e-5, "{name}: trajectory ḣ_g error {worst_h:.3e} relative to m|g|");
        }
        // Sanity: the motion was not trivial (the robot moved and power was exchanged).
        assert!(pmax > 1e-2 && es.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - es.iter().cloned().fold(f64::INFINITY, f64::min) > 1e-3, "{name}: trivial motion");
    }
}

#[test]
fn torque_free_flight_without_gravity_conserves_energy_and_momentum() {
    for (name, m0) in models() {
        let mut m = m0.clone();
        m.gravity = Motion::zero();
        let mut r = rng(32);
        let (mut q, mut v) = random_state(&m, &mut r, 1.0);
        let mut s = sim(&m, &q, 33, false);
        let e0 = s.energy(&q, &v);
        let h0 = s.momentum(&q, &v);
        let (mut de_max, mut dh_max) = (0.0f64, 0.0f64);
        for k in 0..STEPS {
            let (q1, v1) = s.step(&q, &v, k as f64 * DT);
            q = q1;
            v = v1;
            de_max = de_max.max((s.energy(&q, &v) - e0).abs() / e0);
            if m.has_free_flyer {
                let h = s.momentum(&q, &v);
                dh_max = dh_max.max(dist(&h, &h0) / norm(&h0));
            }
        }
        eprintln!("{name}: zero-g torque-free drift: energy {de_max:.3e}, momentum {dh_max:.3e} (E0 = {e0:.3e})");
        assert!(e0 > 1e-3, "{name}: no motion");
        assert!(de_max <= 1e-9, "{name}: relative energy drift {de_max:.3e}");
        assert!(dh_max <= 1e-9, "{name}: relative centroidal momentum drift {dh_max:.3e}");
        // K is the only energy: U = 0 with zero gravity.
        assert_eq!(potential_energy(&m, &mut s.d, &q).unwrap(), 0.0);
    }
}
