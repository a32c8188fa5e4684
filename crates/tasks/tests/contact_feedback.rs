//! Contact-motion feedback (`Contact::with_motion_feedback`): after a contact's first solve (its
//! anchor), its motion rows ask `C q̈ + d = −kp e − kd C q̇` with `e` the frame's drift from the
//! anchor, `[p − p₀, log(R R₀ᵀ)]` for a 6-row planar contact: the feedback rows less the plain
//! rows at the same state are exactly `kp e + kd C v`, and the solve satisfies them.
mod common;
use common::*;
use nalgebra::DVector;
use osid_tasks::{Contact, Controller, ControllerOptions, Friction, MotionFeedback};

fn feet(ctrl: &mut Controller, fb: Option<MotionFeedback>) {
    for (n, f) in [("right_foot", "r_sole"), ("left_foot", "l_sole")] {
        let c = Contact::rectangle(n, f, 0.24, 0.136).with_friction(Friction::Pyramid { mu: 0.7, generators: 4 }).with_motion_feedback(fb);
        ctrl.add_contact(c, 0.0, 0.0).unwrap();
    }
}

#[test]
fn feedback_rows_add_the_pd_of_the_drift() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    let fb = MotionFeedback { kp: 100.0, kd: 20.0 };
    let mut with = Controller::new(m.clone(), ControllerOptions::default());
    let mut plain = Controller::new(m.clone(), ControllerOptions::default());
    feet(&mut with, Some(fb));
    feet(&mut plain, None);
    with.solve(&q0, &vec![0.0; m.nv], 0.0).unwrap();
    let (q, v) = perturbed(&m, &q0, 3, 0.01, 0.1);
    with.solve(&q, &v, 0.001).unwrap();
    plain.solve(&q, &v, 0.001).unwrap();
    let (c, d_with) = with.last_contact_rows();
    let (c_plain, d_plain) = plain.last_contact_rows();
    assert_eq!(c, c_plain);
    let mut d0 = m.create_data();
    let mut d1 = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d0, &q0).unwrap();
    osid_rbd::forward_kinematics(&m, &mut d1, &q).unwrap();
    let mut e = DVector::zeros(12);
    for (k, f) in ["r_sole", "l_sole"].iter().enumerate() {
        let (a, b) = (osid_rbd::frame_placement(&m, &d0, m.frame_id(f).unwrap()), osid_rbd::frame_placement(&m, &d1, m.frame_id(f).unwrap()));
        let rot = osid_rbd::spatial::log3(&(b.rotation * a.rotation.transpose()));
        for i in 0..3 {
            e[6 * k + i] = b.translation[i] - a.translation[i];
            e[6 * k + 3 + i] = rot[i];
        }
    }
    assert!(e.amax() > 1e-4, "the perturbation moved the feet: {}", e.amax());
    let expected = e * fb.kp + c * DVector::from_column_slice(&v) * fb.kd;
    let diff = (d_with - d_plain - &expected).amax();
    assert!(diff <= 1e-9 * (1.0 + expected.amax()), "feedback term off by {diff:.3e} (|kp e + kd C v| {:.3e})", expected.amax());
    assert!(residuals(&with).contact_acc <= 1e-8);
}

#[test]
fn negative_feedback_gains_are_refused() {
    let m = hrp2c();
    let mut ctrl = Controller::new(m, ControllerOptions::default());
    let c = Contact::point("p", "r_sole").with_motion_feedback(Some(MotionFeedback { kp: -1.0, kd: 0.0 }));
    let e = ctrl.add_contact(c, 0.0, 0.0).unwrap_err();
    assert!(e.to_string().contains("motion feedback gains"), "{e}");
}
