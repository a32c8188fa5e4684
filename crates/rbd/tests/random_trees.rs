//! Property test on random URDF trees: random size, depth and branching (each link's parent is
//! drawn among the earlier links, biased towards the latest for depth), joint types among
//! revolute / continuous / prismatic / fixed, random (non-normalised, non-axis-aligned) axes,
//! random joint origins and physically valid random inertias (boxes of random size and density,
//! rotated and offset), with or without a free-flyer. On each model and a random state:
//! * `RNEA(q, v, ABA(q, v, τ)) = τ` (1e-9 relative to `‖τ‖ + ‖b‖`);
//! * `M` symmetric (1e-13 relative) and positive definite (Cholesky succeeds);
//! * `max|B Bᵀ M − I| ≤ 1e-10 · max(1, κ(M) · 1e-6)` (see tests/ltdl.rs for the scaling).
mod common;
use common::*;
use nalgebra::DMatrix;
use osid_rbd::*;
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct LinkSpec {
    parent: usize,
    kind: u8, // 0 revolute, 1 continuous, 2 prismatic, 3 fixed
    axis: [f64; 3],
    xyz: [f64; 3],
    rpy: [f64; 3],
    mass: f64,
    size: [f64; 3],
    com: [f64; 3],
    irpy: [f64; 3],
}

fn v3() -> impl Strategy<Value = [f64; 3]> {
    [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64]
}

fn link_spec(i: usize) -> impl Strategy<Value = LinkSpec> {
    // Parent among 0..i, half the time the previous link (long chains), otherwise any earlier one.
    let parent = prop_oneof![Just(i.saturating_sub(1)), 0..i.max(1)];
    let axis = v3().prop_filter("non-degenerate axis", |a| a.iter().map(|x| x * x).sum::<f64>() > 0.01);
    (parent, 0u8..4, axis, v3(), v3(), 0.05..5.0f64, [0.02..0.5f64, 0.02..0.5f64, 0.02..0.5f64], v3(), v3()).prop_map(
        |(parent, kind, axis, xyz, rpy, mass, size, com, irpy)| LinkSpec { parent, kind, axis, xyz, rpy, mass, size, com, irpy },
    )
}

fn tree() -> impl Strategy<Value = (Vec<LinkSpec>, bool)> {
    (1usize..9).prop_flat_map(|n| {
        let links: Vec<_> = (1..=n).map(link_spec).collect();
        (links, any::<bool>())
    })
}

fn to_urdf(links: &[LinkSpec]) -> String {
    let mut s = String::from("<robot name=\"random\">\n");
    let inertial = |l: Option<&LinkSpec>| -> String {
        let (m, sz, c, r) = match l {
            Some(l) => (l.mass, l.size, l.com, l.irpy),
            None => (2.0, [0.3, 0.2, 0.1], [0.0; 3], [0.0; 3]),
        };
        let (a, b, cc) = (sz[0] * sz[0], sz[1] * sz[1], sz[2] * sz[2]);
        format!(
            "<inertial><origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><mass value=\"{m}\"/><inertia ixx=\"{}\" iyy=\"{}\" izz=\"{}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>",
            0.1 * c[0], 0.1 * c[1], 0.1 * c[2], r[0], r[1], r[2],
            m / 12.0 * (b + cc), m / 12.0 * (a + cc), m / 12.0 * (a + b)
        )
    };
    s += &format!("<link name=\"l0\">{}</link>\n", inertial(None));
    for (i, l) in links.iter().enumerate() {
        let k = i + 1;
        s += &format!("<link name=\"l{k}\">{}</link>\n", inertial(Some(l)));
        let kind = ["revolute", "continuous", "prismatic", "fixed"][l.kind as usize];
        // Joint names with a random-looking prefix so that the sibling order (by name) differs
        // from the creation order.
        let name = format!("j{}_{k}", (k * 7919) % 13);
        s += &format!(
            "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"l{}\"/><child link=\"l{k}\"/><origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/><limit lower=\"-1.5\" upper=\"1.5\" effort=\"10\" velocity=\"2\"/></joint>\n",
            l.parent, 0.3 * l.xyz[0], 0.3 * l.xyz[1], 0.3 * l.xyz[2], 3.0 * l.rpy[0], 3.0 * l.rpy[1], 3.0 * l.rpy[2], l.axis[0], l.axis[1], l.axis[2]
        );
    }
    s + "</robot>\n"
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]
    #[test]
    fn random_trees_satisfy_dynamics_identities((links, ff) in tree(), seed in any::<u64>()) {
        let urdf = to_urdf(&links);
        let all_fixed = links.iter().all(|l| l.kind == 3);
        let res = Model::from_urdf_str(&urdf, &UrdfOptions { free_flyer: ff, ..Default::default() });
        if all_fixed && !ff {
            // No degree of freedom: a typed error, nothing else to check.
            prop_assert!(matches!(res, Err(RbdError::MalformedUrdf(_))), "{:?}", res);
            return Ok(());
        }
        let m = res.map_err(|e| TestCaseError::fail(format!("{e}\n{urdf}")))?;
        let mut d = m.create_data();
        let mut r = rng(seed);
        let (q, v) = random_state(&m, &mut r, 2.0);
        let tau = rand_vec(&mut r, m.nv, 10.0);
        // RNEA ∘ ABA = id.
        let b = nonlinear_effects(&m, &mut d, &q, &v).unwrap().to_vec();
        let a = aba(&m, &mut d, &q, &v, &tau, None).unwrap().to_vec();
        let t2 = rnea(&m, &mut d, &q, &v, &a, None).unwrap().to_vec();
        let e = dist(&t2, &tau);
        prop_assert!(e <= 1e-9 * (norm(&tau) + norm(&b)).max(1.0), "RNEA(ABA(τ)) error {e:.3e}\n{urdf}");
        // M SPD.
        crba_ltdl(&m, &mut d, &q).unwrap();
        let mm = d.M.clone();
        let scale = max_abs(&mm);
        prop_assert!(max_abs(&(&mm - mm.transpose())) <= 1e-13 * scale);
        prop_assert!(mm.clone().cholesky().is_some(), "M not SPD\n{urdf}");
        // B Bᵀ M = I.
        let bd = b_dense(&m, &d).unwrap();
        let err = max_abs(&(&bd * bd.transpose() * &mm - DMatrix::identity(m.nv, m.nv)));
        let ev = mm.clone().symmetric_eigenvalues();
        let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        let tol = 1e-10 * (hi / lo * 1e-6).max(1.0);
        prop_assert!(err <= tol, "max|BBᵀM − I| = {err:.3e} > {tol:.1e} (κ = {:.3e})\n{urdf}", hi / lo);
    }
}
