//! Lie-group operations on configurations: `integrate ∘ difference = id`, `q ⊖ q = 0`,
//! `q ⊕ 0 = q`, `difference ∘ integrate = id` for small enough `v`. Tolerance 1e-12 (absolute, on
//! unit-scale vectors); the free-flyer quaternion is compared up to sign (`q` and `−q` are the
//! same rotation).
mod common;
use common::*;
use osid_rbd::*;

const TOL: f64 = 1e-12;

/// Distance between configurations with the free-flyer quaternion taken up to sign.
fn config_dist(m: &Model, a: &[f64], b: &[f64]) -> f64 {
    let mut b = b.to_vec();
    if m.has_free_flyer {
        let i = m.idx_q[1] + 3;
        let dot: f64 = (0..4).map(|k| a[i + k] * b[i + k]).sum();
        if dot < 0.0 {
            for k in 0..4 {
                b[i + k] = -b[i + k];
            }
        }
    }
    dist(a, &b)
}

#[test]
fn integrate_difference_round_trips() {
    for (name, m) in models() {
        let mut r = rng(40);
        for it in 0..20 {
            let q0 = random_configuration(&m, &mut r);
            let q1 = random_configuration(&m, &mut r);
            m.check_q(&q0).unwrap();
            let dv = diff(&m, &q0, &q1);
            let q1b = integ(&m, &q0, &dv);
            let e = config_dist(&m, &q1, &q1b);
            assert!(e <= TOL, "{name} #{it}: q1 vs q0 ⊕ (q1 ⊖ q0): {e:.3e}");
            assert!(norm(&diff(&m, &q0, &q0)) <= TOL, "{name}: q ⊖ q ≠ 0");
            assert!(config_dist(&m, &q0, &integ(&m, &q0, &vec![0.0; m.nv])) <= TOL, "{name}: q ⊕ 0 ≠ q");
            // difference ∘ integrate = id for |v| small enough that rotations stay below π.
            let v = rand_vec(&mut r, m.nv, 1.0);
            let v2 = diff(&m, &q0, &integ(&m, &q0, &v));
            assert_close(&format!("{name} (q ⊕ v) ⊖ q"), &v2, &v, TOL);
            // A negated quaternion is the same configuration: the difference is zero.
            if m.has_free_flyer {
                let mut qn = q0.clone();
                for k in 3..7 {
                    qn[k] = -qn[k];
                }
                assert!(norm(&diff(&m, &q0, &qn)) <= TOL, "{name}: −quat not identified");
            }
        }
    }
}

#[test]
fn free_flyer_twist_is_in_the_base_frame() {
    // Pure translation along the base's x axis moves the base along R e_x in the world.
    let m = synth(true);
    let mut r = rng(41);
    let q = random_configuration(&m, &mut r);
    let mut v = vec![0.0; m.nv];
    v[0] = 0.3;
    let q1 = integ(&m, &q, &v);
    let mut d = m.create_data();
    forward_kinematics(&m, &mut d, &q).unwrap();
    let rot = d.oMi[1].rotation;
    let want = d.oMi[1].translation + rot * nalgebra::Vector3::new(0.3, 0.0, 0.0);
    assert_close("base translation", &q1[0..3], want.as_slice(), TOL);
    // Continuous joints stay on the unit circle and rotate by v.
    let j = m.names.iter().position(|n| n == "b_elbow").unwrap();
    let (iq, iv) = (m.idx_q[j], m.idx_v[j]);
    let mut v = vec![0.0; m.nv];
    v[iv] = 0.7;
    let q2 = integ(&m, &q, &v);
    let a0 = q[iq + 1].atan2(q[iq]);
    let a1 = q2[iq + 1].atan2(q2[iq]);
    let dang = (a1 - a0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    assert!((dang - 0.7).abs() < TOL && (q2[iq].hypot(q2[iq + 1]) - 1.0).abs() < TOL);
}

#[test]
fn neutral_and_random_configurations_are_valid() {
    for (name, m) in models() {
        let q = neutral(&m);
        m.check_q(&q).unwrap();
        let mut r = rng(42);
        for _ in 0..50 {
            let q = random_configuration(&m, &mut r);
            m.check_q(&q).unwrap_or_else(|e| panic!("{name}: {e}"));
            for j in 1..m.njoints {
                if let JointKind::Revolute { .. } | JointKind::Prismatic { .. } = m.joints[j] {
                    let i = m.idx_q[j];
                    assert!(q[i] >= m.lower_position_limit[i] && q[i] <= m.upper_position_limit[i], "{name}: {} out of limits", m.names[j]);
                }
            }
        }
    }
}
