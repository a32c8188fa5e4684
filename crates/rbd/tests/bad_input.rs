//! Bad input: each case must give the expected typed `RbdError` whose message names the culprit
//! (link, joint, frame or argument), and no public function may panic on garbage.
mod common;
use common::*;
use osid_rbd::*;
use rand::Rng;
use std::panic::{AssertUnwindSafe, catch_unwind};

const INERTIAL: &str = r#"<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{INERTIAL}</link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#)
}

const LIM: &str = r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn robot(parts: &[String]) -> String {
    format!(r#"<robot name="bad">{}</robot>"#, parts.concat())
}

fn load(urdf: &str) -> Result<Model> {
    Model::from_urdf_str(urdf, &UrdfOptions::default())
}

/// Loads and expects an error whose message contains every string of `names`.
#[track_caller]
fn expect_err(urdf: &str, names: &[&str]) -> RbdError {
    let e = load(urdf).expect_err("this URDF must be rejected");
    let msg = e.to_string();
    for n in names {
        assert!(msg.contains(n), "error message {msg:?} does not mention {n:?}");
    }
    e
}

#[test]
fn malformed_xml() {
    for text in ["<robot name=\"r\"><link name=\"a\">", "not xml at all", "", "<robot name=\"r\"></robot>", "<robot><link/></robot>"] {
        let e = load(text).expect_err(text);
        assert!(matches!(e, RbdError::MalformedUrdf(_)), "{text:?}: {e:?}");
        assert!(e.to_string().starts_with("malformed URDF"), "{e}");
    }
}

#[test]
fn missing_links() {
    let e = expect_err(&robot(&[link("a"), link("b"), joint("j_ok", "fixed", "a", "b", ""), joint("jp", "revolute", "ghost_parent", "b", LIM)]), &["jp", "ghost_parent", "parent"]);
    assert!(matches!(e, RbdError::MissingLink { role: "parent", .. }), "{e:?}");
    let e = expect_err(&robot(&[link("a"), joint("jc", "revolute", "a", "ghost_child", LIM)]), &["jc", "ghost_child", "child"]);
    assert!(matches!(e, RbdError::MissingLink { role: "child", .. }), "{e:?}");
}

#[test]
fn cycles_and_two_parents() {
    // A pure loop: no root at all.
    let e = expect_err(&robot(&[link("loop_a"), link("loop_b"), joint("j1", "revolute", "loop_a", "loop_b", LIM), joint("j2", "revolute", "loop_b", "loop_a", LIM)]), &["cycle", "loop_a", "loop_b"]);
    assert!(matches!(e, RbdError::NotATree(_)), "{e:?}");
    // A loop hanging apart from a proper root.
    let e = expect_err(
        &robot(&[link("root"), link("cyc_a"), link("cyc_b"), joint("j1", "revolute", "cyc_a", "cyc_b", LIM), joint("j2", "revolute", "cyc_b", "cyc_a", LIM)]),
        &["cycle", "cyc_a", "cyc_b"],
    );
    assert!(matches!(e, RbdError::NotATree(_)), "{e:?}");
    // A loop closed back onto the tree: a link with two parents.
    let e = expect_err(
        &robot(&[link("r"), link("a"), link("b"), joint("j1", "revolute", "r", "a", LIM), joint("j2", "revolute", "a", "b", LIM), joint("j3", "revolute", "b", "a", LIM)]),
        &["'a'", "two parents"],
    );
    assert!(matches!(e, RbdError::NotATree(_)), "{e:?}");
    // Diamond: two parents without a loop.
    let e = expect_err(
        &robot(&[link("r"), link("p1"), link("p2"), link("kid"), joint("j1", "revolute", "r", "p1", LIM), joint("j2", "revolute", "r", "p2", LIM), joint("j3", "fixed", "p1", "kid", ""), joint("j4", "fixed", "p2", "kid", "")]),
        &["kid", "two parents"],
    );
    assert!(matches!(e, RbdError::NotATree(_)), "{e:?}");
    // Self loop and several roots.
    let e = expect_err(&robot(&[link("selfie"), joint("js", "revolute", "selfie", "selfie", LIM)]), &["js", "selfie"]);
    assert!(matches!(e, RbdError::NotATree(_)), "{e:?}");
    let e = expect_err(&robot(&[link("r1"), link("r2"), link("c"), joint("j", "revolute", "r1", "c", LIM)]), &["r1", "r2"]);
    assert!(matches!(e, RbdError::NotATree(_)), "{e:?}");
}

#[test]
fn bad_masses_and_inertias() {
    // Zero mass on a leaf moving body.
    let e = expect_err(&robot(&[link("a"), r#"<link name="ghost_leaf"/>"#.into(), joint("j_leaf", "revolute", "a", "ghost_leaf", LIM)]), &["j_leaf", "ghost_leaf", "zero mass"]);
    assert!(matches!(e, RbdError::InvalidInertia { .. }), "{e:?}");
    // ... but allowed by the option, and fine when a massive child hangs below it.
    let u = robot(&[link("a"), r#"<link name="ghost_leaf"/>"#.into(), joint("j_leaf", "revolute", "a", "ghost_leaf", LIM)]);
    Model::from_urdf_str(&u, &UrdfOptions { allow_massless_bodies: true, ..Default::default() }).unwrap();
    load(&robot(&[link("a"), r#"<link name="mid"/>"#.into(), link("c"), joint("j1", "revolute", "a", "mid", LIM), joint("j2", "revolute", "mid", "c", LIM)])).unwrap();
    // Negative mass.
    let neg = r#"<link name="heavy_neg"><inertial><mass value="-2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#;
    let e = expect_err(&robot(&[link("a"), neg.into(), joint("jn", "revolute", "a", "heavy_neg", LIM)]), &["heavy_neg", "negative mass"]);
    assert!(matches!(e, RbdError::InvalidInertia { .. }), "{e:?}");
    // Non-finite mass.
    let inf = r#"<link name="inf_link"><inertial><mass value="inf"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#;
    let e = expect_err(&robot(&[link("a"), inf.into(), joint("ji", "revolute", "a", "inf_link", LIM)]), &["inf_link", "mass"]);
    assert!(matches!(e, RbdError::NonFinite { field: "mass", .. }), "{e:?}");
    // Not positive semidefinite rotational inertia.
    let npsd = r#"<link name="npsd"><inertial><mass value="1"/><inertia ixx="-0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#;
    let u = robot(&[link("a"), npsd.into(), joint("jq", "revolute", "a", "npsd", LIM)]);
    let e = expect_err(&u, &["npsd", "semidefinite", "allow_invalid_inertias"]);
    assert!(matches!(e, RbdError::InvalidInertia { .. }), "{e:?}");
    // ... accepted as written behind the option, which still refuses a negative mass.
    let allow = UrdfOptions { allow_invalid_inertias: true, ..Default::default() };
    let m = Model::from_urdf_str(&u, &allow).unwrap();
    assert_eq!(m.inertias[1].rotational[(0, 0)], -0.1);
    let u = robot(&[link("a"), neg.into(), joint("jn", "revolute", "a", "heavy_neg", LIM)]);
    assert!(matches!(Model::from_urdf_str(&u, &allow), Err(RbdError::InvalidInertia { .. })));
}

/// Elements osid does not read are skipped, among them an empty `<texture/>` (iCub's materials),
/// which urdf-rs alone refuses for its missing `filename`.
#[test]
fn unread_elements_are_skipped() {
    let visual = r#"<visual><geometry><box size="1 1 1"/></geometry><material name="m"><color rgba="1 0 0 1"/><texture/></material></visual>"#;
    let a = format!(r#"<link name="a">{INERTIAL}{visual}</link>"#);
    let extra = r#"<material name="top"><texture/></material><gazebo reference="a"><sensor name="s"/></gazebo><transmission name="t"><type>x</type></transmission>"#;
    let m = load(&robot(&[a, link("b"), joint("j", "revolute", "a", "b", LIM), extra.into()])).unwrap();
    assert_eq!(m.nv, 1);
    assert_eq!(m.geometries[0].rgba, Some([1.0, 0.0, 0.0, 1.0]));
}

#[test]
fn bad_axes_limits_and_joint_types() {
    let lim = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
    for (axis, reason) in [("0 0 0", "zero"), ("nan 0 1", "non-finite"), ("0 inf 0", "non-finite")] {
        for kind in ["revolute", "prismatic", "continuous"] {
            let extra = format!(r#"<axis xyz="{axis}"/>{lim}"#);
            let e = expect_err(&robot(&[link("a"), link("b"), joint("axis_joint", kind, "a", "b", &extra)]), &["axis_joint", reason]);
            assert!(matches!(e, RbdError::InvalidAxis { .. }), "{kind} {axis}: {e:?}");
        }
    }
    let e = expect_err(&robot(&[link("a"), link("b"), joint("lim_joint", "revolute", "a", "b", r#"<axis xyz="0 0 1"/><limit lower="2" upper="1" effort="1" velocity="1"/>"#)]), &["lim_joint", "lower 2 > upper 1"]);
    assert!(matches!(e, RbdError::InvalidLimits { .. }), "{e:?}");
    let e = expect_err(&robot(&[link("a"), link("b"), joint("neg_eff", "prismatic", "a", "b", r#"<axis xyz="0 0 1"/><limit lower="0" upper="1" effort="-1" velocity="1"/>"#)]), &["neg_eff", "negative effort"]);
    assert!(matches!(e, RbdError::InvalidLimits { .. }), "{e:?}");
    for kind in ["floating", "planar"] {
        let e = expect_err(&robot(&[link("a"), link("b"), joint("odd_joint", kind, "a", "b", LIM)]), &["odd_joint", kind]);
        assert!(matches!(e, RbdError::UnsupportedJoint { kind: ref k, .. } if k == kind), "{e:?}");
    }
    // Non-finite joint origin.
    let e = expect_err(&robot(&[link("a"), link("b"), joint("jo", "revolute", "a", "b", &format!(r#"<origin xyz="0 nan 0"/>{LIM}"#))]), &["'b'", "joint origin"]);
    assert!(matches!(e, RbdError::NonFinite { field: "joint origin", .. }), "{e:?}");
    // Duplicates; a model without any degree of freedom.
    let e = expect_err(&robot(&[link("a"), link("a")]), &["duplicate link", "'a'"]);
    assert!(matches!(e, RbdError::MalformedUrdf(_)), "{e:?}");
    let e = expect_err(&robot(&[link("a"), link("b"), link("c"), joint("dup", "fixed", "a", "b", ""), joint("dup", "fixed", "a", "c", "")]), &["duplicate joint", "dup"]);
    assert!(matches!(e, RbdError::MalformedUrdf(_)), "{e:?}");
    let e = expect_err(&robot(&[link("a"), link("b"), joint("weld", "fixed", "a", "b", "")]), &["no degree of freedom"]);
    assert!(matches!(e, RbdError::MalformedUrdf(_)), "{e:?}");
    // ... which the free-flyer fixes.
    Model::from_urdf_str(&robot(&[link("a"), link("b"), joint("weld", "fixed", "a", "b", "")]), &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap();
}

#[test]
fn missing_file_and_unknown_names() {
    let e = Model::from_urdf_file("/nonexistent/dir/robot_that_is_not_here.urdf", &UrdfOptions::default()).unwrap_err();
    assert!(matches!(e, RbdError::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("robot_that_is_not_here.urdf"), "{e}");
    let m = synth(true);
    let e = m.frame_id("nope").unwrap_err();
    assert_eq!(e, RbdError::UnknownFrame("nope".into()));
    assert!(e.to_string().contains("nope"));
    let e = m.joint_id("no_such_joint").unwrap_err();
    assert!(matches!(e, RbdError::UnknownJoint(_)) && e.to_string().contains("no_such_joint"));
    assert!(m.frame_id("tip").is_ok() && m.joint_id("b_elbow").is_ok());
    let e = "sideways".parse::<ReferenceFrame>().unwrap_err();
    assert!(e.to_string().contains("sideways"));
    let mut m2 = m.clone();
    assert!(matches!(m2.add_frame("f", m.njoints, SE3::identity()), Err(RbdError::InvalidArgument(_))));
    let bad = SE3::new(nalgebra::Matrix3::identity(), nalgebra::Vector3::new(f64::NAN, 0.0, 0.0));
    let e = m2.add_frame("nan_frame", 1, bad).unwrap_err();
    assert!(e.to_string().contains("nan_frame"));
}

#[test]
fn bad_state_vectors() {
    let m = synth(true);
    let mut d = m.create_data();
    let q = neutral(&m);
    let z = vec![0.0; m.nv];
    let wrong = |e: RbdError, what: &str, expected: usize, got: usize| {
        assert_eq!(e, RbdError::WrongLength { what: match what { "q" => "q", "v" => "v", "a" => "a", "tau" => "tau", _ => "f_ext" }, expected, got });
        assert!(e.to_string().starts_with(&format!("{what} has length {got}")), "{e}");
    };
    wrong(rnea(&m, &mut d, &q[1..], &z, &z, None).unwrap_err(), "q", m.nq, m.nq - 1);
    wrong(rnea(&m, &mut d, &q, &z[1..], &z, None).unwrap_err(), "v", m.nv, m.nv - 1);
    wrong(rnea(&m, &mut d, &q, &z, &[z.clone(), vec![0.0]].concat(), None).unwrap_err(), "a", m.nv, m.nv + 1);
    wrong(aba(&m, &mut d, &q, &z, &[], None).unwrap_err(), "tau", m.nv, 0);
    wrong(rnea(&m, &mut d, &q, &z, &z, Some(&[Force::zero()])).unwrap_err(), "f_ext", m.njoints, 1);
    wrong(aba(&m, &mut d, &q, &z, &z, Some(&[Force::zero()])).unwrap_err(), "f_ext", m.njoints, 1);
    // NaN / inf.
    let mut qn = q.clone();
    qn[8] = f64::NAN;
    assert_eq!(crba(&m, &mut d, &qn).unwrap_err(), RbdError::NonFiniteInput { what: "q", index: 8 });
    let mut vn = z.clone();
    vn[3] = f64::INFINITY;
    let e = forward_kinematics_v(&m, &mut d, &q, &vn).unwrap_err();
    assert_eq!(e, RbdError::NonFiniteInput { what: "v", index: 3 });
    assert!(e.to_string().contains("v contains a non-finite value at index 3"));
    let mut fe = vec![Force::zero(); m.njoints];
    fe[2].angular.y = f64::NAN;
    assert_eq!(rnea(&m, &mut d, &q, &z, &z, Some(&fe)).unwrap_err(), RbdError::NonFiniteInput { what: "f_ext", index: 2 });
    assert_eq!(aba(&m, &mut d, &q, &z, &z, Some(&fe)).unwrap_err(), RbdError::NonFiniteInput { what: "f_ext", index: 2 });
    // Quaternion norm.
    let mut qb = q.clone();
    qb[6] = 2.0;
    let e = forward_kinematics(&m, &mut d, &qb).unwrap_err();
    assert!(matches!(e, RbdError::BadQuaternion { what: "q", norm } if (norm - 2.0).abs() < 1e-12), "{e:?}");
    assert!(e.to_string().contains("quaternion") && e.to_string().contains('2'));
    // Zero (cos, sin) of a continuous joint names the joint.
    let j = m.joint_id("b_elbow").unwrap();
    let mut qc = q.clone();
    qc[m.idx_q[j]] = 0.0;
    qc[m.idx_q[j] + 1] = 0.0;
    let e = kinetic_energy(&m, &mut d, &qc, &z).unwrap_err();
    assert!(matches!(e, RbdError::InvalidArgument(ref s) if s.contains("b_elbow")), "{e:?}");
    // integrate / difference output sizes.
    let mut out = vec![0.0; m.nq + 1];
    assert!(matches!(integrate(&m, &q, &z, &mut out), Err(RbdError::WrongLength { what: "out", .. })));
    let mut out = vec![0.0; 2];
    assert!(matches!(difference(&m, &q, &q, &mut out), Err(RbdError::WrongLength { what: "out", .. })));
}

#[test]
fn data_from_another_model() {
    let m = synth(true);
    let other = chain();
    let mut d = other.create_data();
    let q = neutral(&m);
    let z = vec![0.0; m.nv];
    let check = |e: RbdError| assert!(matches!(e, RbdError::InvalidArgument(ref s) if s.contains("another model")), "{e:?}");
    check(d.check(&m).unwrap_err());
    check(forward_kinematics(&m, &mut d, &q).unwrap_err());
    check(crba(&m, &mut d, &q).unwrap_err());
    check(rnea(&m, &mut d, &q, &z, &z, None).unwrap_err());
    check(aba(&m, &mut d, &q, &z, &z, None).unwrap_err());
    check(centroidal_map(&m, &mut d, &q).unwrap_err());
    check(crba_ltdl(&m, &mut d, &q).unwrap_err());
    check(ltdl_factorize(&m, &mut d).unwrap_err());
    // A factorization made for `other` must not be usable with `m`.
    crba_ltdl(&other, &mut d, &neutral(&other)).unwrap();
    let mut x = vec![1.0; m.nv];
    check(b_mul(&m, &d, &mut x).unwrap_err());
    assert!(d.check(&other).is_ok());
}

/// A random "garbage" vector: usually the right length, sometimes off by one or empty; entries
/// usually ordinary, sometimes NaN, ±inf, huge or tiny.
fn garbage(r: &mut rand_chacha::ChaCha8Rng, n: usize) -> Vec<f64> {
    let len = match r.random_range(0..10) {
        0 => 0,
        1 => n + 1,
        2 => n.saturating_sub(1),
        _ => n,
    };
    (0..len)
        .map(|_| match r.random_range(0..20) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 1e300 * (r.random::<f64>() - 0.5),
            4 => 1e-300,
            5 => 0.0,
            _ => 4.0 * (r.random::<f64>() - 0.5),
        })
        .collect()
}

/// Every public function on garbage input inside `catch_unwind`: errors are fine, panics are not.
/// Functions without a `Result` (frame accessors, `*_from_placements`, `update_frame_placements`)
/// take indices and a `Data` that the caller guarantees valid; they get valid frame indices and
/// matching `Data` here, but whatever garbage state the failed or succeeded calls left in it.
#[test]
fn nothing_panics_on_garbage() {
    let models = [synth(true), synth(false), chain(), hrp2c()];
    let mut r = rng(50);
    let mut n_ok = 0usize;
    let mut n_err = 0usize;
    for it in 0..400 {
        let m = &models[it % models.len()];
        let other = &models[(it + 1) % models.len()];
        let mut d = if r.random_range(0..8) == 0 { other.create_data() } else { m.create_data() };
        // Start from a valid configuration most of the time so the deeper code paths run.
        let mut q = if r.random_bool(0.5) { random_configuration(m, &mut r) } else { garbage(&mut r, m.nq) };
        if q.len() == m.nq && r.random_bool(0.3) {
            let k = r.random_range(0..m.nq);
            q[k] = [f64::NAN, 1e200, -0.0, 3.0][r.random_range(0..4)];
        }
        let v = garbage(&mut r, m.nv);
        let a = garbage(&mut r, m.nv);
        let tau = garbage(&mut r, m.nv);
        let nf = if r.random_bool(0.8) { m.njoints } else { r.random_range(0..m.njoints + 2) };
        let fext: Vec<Force> = (0..nf).map(|_| Force::from_slice(&{ let g = garbage(&mut r, 6); if g.len() == 6 { g } else { vec![0.0; 6] } })).collect();
        let fe = if r.random_bool(0.5) { Some(&fext[..]) } else { None };
        let mut x = garbage(&mut r, m.nv);
        let frame = r.random_range(0..m.frames.len());
        let rf = [ReferenceFrame::Local, ReferenceFrame::World, ReferenceFrame::LocalWorldAligned][r.random_range(0..3)];
        let mut rs = rng(it as u64);
        let res = catch_unwind(AssertUnwindSafe(|| {
            let mut results: Vec<Result<()>> = vec![
                m.check_q(&q),
                m.check_v("v", &v),
                forward_kinematics(m, &mut d, &q),
                forward_kinematics_v(m, &mut d, &q, &v),
                forward_kinematics_va(m, &mut d, &q, &v, &a),
                forward_kinematics_drift(m, &mut d, &q, &v),
                center_of_mass(m, &mut d, &q, Some(&v), Some(&a)).map(|_| ()),
                center_of_mass(m, &mut d, &q, None, None).map(|_| ()),
                center_of_mass_drift(m, &mut d, &q, &v).map(|_| ()),
                jacobian_center_of_mass(m, &mut d, &q).map(|_| ()),
                crba(m, &mut d, &q).map(|_| ()),
                rnea(m, &mut d, &q, &v, &a, fe).map(|_| ()),
                aba(m, &mut d, &q, &v, &tau, fe).map(|_| ()),
                nonlinear_effects(m, &mut d, &q, &v).map(|_| ()),
                generalized_gravity(m, &mut d, &q).map(|_| ()),
                centroidal_map(m, &mut d, &q).map(|_| ()),
                centroidal_momentum_drift(m, &mut d, &q, &v).map(|_| ()),
                kinetic_energy(m, &mut d, &q, &v).map(|_| ()),
                potential_energy(m, &mut d, &q).map(|_| ()),
                integrate(m, &q, &v, &mut vec![0.0; m.nq]),
                difference(m, &q, &tau, &mut vec![0.0; m.nv]),
                m.with_armature(&a).map(|_| ()),
                m.clone().add_frame("g", frame % m.njoints, SE3::identity()).map(|_| ()),
                crba_ltdl(m, &mut d, &q),
                ltdl_factorize(m, &mut d),
                b_mul(m, &d, &mut x),
                bt_mul(m, &d, &mut x),
                b_inv_mul(m, &d, &mut x),
                b_inv_t_mul(m, &d, &mut x),
                minv_mul(m, &d, &mut x),
                b_dense(m, &d).map(|_| ()),
            ];
            let mut jm = nalgebra::DMatrix::from_element(r_len(&x, 6), r_len(&x, m.nv), 0.5);
            results.push(mul_b_right(m, &d, &mut jm));
            results.push(mul_bt_right(m, &d, &mut jm));
            let mut xm = nalgebra::DMatrix::from_element(r_len(&x, m.nv), 3, 0.5);
            results.push(b_mul_mat(m, &d, &mut xm));
            results.push(bt_mul_mat(m, &d, &mut xm));
            results.push(b_inv_mul_mat(m, &d, &mut xm));
            results.push(b_inv_t_mul_mat(m, &d, &mut xm));
            let _ = random_configuration(m, &mut rs);
            let _ = neutral(m);
            if d.check(m).is_ok() {
                update_frame_placements(m, &mut d);
                let _ = frame_placement(m, &d, frame);
                let _ = frame_jacobian(m, &d, frame, rf);
                let _ = frame_velocity(m, &d, frame, rf);
                let _ = frame_classical_acceleration(m, &d, frame, rf);
                compute_joint_jacobians(m, &mut d);
                jacobian_com_from_placements(m, &mut d);
                centroidal_map_from_placements(m, &mut d);
            }
            results
        }));
        match res {
            Ok(results) => {
                for r in results {
                    if r.is_ok() {
                        n_ok += 1
                    } else {
                        n_err += 1
                    }
                }
            }
            Err(p) => {
                let msg = p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()));
                panic!("iteration {it} on {}: a public function panicked: {msg:?}\n q = {q:?}\n v = {v:?}\n tau = {tau:?}", m.name);
            }
        }
    }
    // Both outcomes were exercised.
    assert!(n_ok > 1000 && n_err > 1000, "ok {n_ok}, err {n_err}");
}

/// Rows/cols for a garbage matrix: the right size unless `x` (a garbage vector) had the wrong one.
fn r_len(x: &[f64], n: usize) -> usize {
    if x.len() == n || x.is_empty() { n } else { n + 1 }
}

/// Loader robustness: truncations and byte flips of a valid URDF never panic.
#[test]
fn loader_never_panics_on_mangled_urdf() {
    let src = SYNTH_URDF.as_bytes();
    let mut r = rng(51);
    for it in 0..300 {
        let mut b = src.to_vec();
        match it % 3 {
            0 => b.truncate(r.random_range(0..src.len())),
            1 => {
                for _ in 0..r.random_range(1..8) {
                    let k = r.random_range(0..b.len());
                    b[k] = r.random();
                }
            }
            _ => {
                let k = r.random_range(0..b.len());
                let n = r.random_range(0..40).min(b.len() - k);
                b.drain(k..k + n);
            }
        }
        let text = String::from_utf8_lossy(&b).into_owned();
        let res = catch_unwind(|| {
            for ff in [true, false] {
                if let Ok(m) = Model::from_urdf_str(&text, &UrdfOptions { free_flyer: ff, ..Default::default() }) {
                    let mut d = m.create_data();
                    let q = neutral(&m);
                    let z = vec![0.0; m.nv];
                    let _ = crba(&m, &mut d, &q);
                    let _ = rnea(&m, &mut d, &q, &z, &z, None);
                }
            }
        });
        assert!(res.is_ok(), "loader panicked on input #{it}: {text:?}");
    }
}
