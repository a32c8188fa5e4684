//! Strict priority (each level's slack equals the slack of that level solved with only the levels
//! above it) and bad input (typed errors or a best-effort result with a status naming the task).
mod common;
use common::*;
use nalgebra::Vector3;
use osid_rbd::SE3;
use osid_tasks::tasks::*;
use osid_tasks::*;

fn build(m: &std::sync::Arc<osid_rbd::Model>, q: &[f64], upto: usize, form: Formulation) -> Controller {
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
    soles(&mut ctrl, 0.24, 0.136, Friction::Pyramid { mu: 0.6, generators: 4 });
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
    let c = osid_rbd::center_of_mass(m, &mut d, q, None, None).unwrap();
    let l = osid_rbd::frame_placement(m, &d, m.frame_id("l_wrist").unwrap());
    // Conflicting, partly infeasible levels: lifting the right foot, which is in contact
    // (infeasible: its slack is the whole task), a CoM, a left-hand target, a posture.
    let rs = osid_rbd::frame_placement(m, &d, m.frame_id("r_sole").unwrap());
    let tasks: Vec<Box<dyn Task>> = vec![
        Box::new(JointPositionLimits::new("limits")),
        Box::new(Se3::new("right_foot_up", "r_sole", SE3::new(rs.rotation, rs.translation + Vector3::new(0.0, 0.0, 0.1)), Gains::critical(100.0))),
        Box::new(Com::new("com", c + Vector3::new(-0.05, 0.04, -0.02), Gains::critical(50.0))),
        Box::new(Se3::new("left_hand", "l_wrist", SE3::new(l.rotation, l.translation + Vector3::new(0.3, 0.2, 0.3)), Gains::critical(50.0))),
        Box::new(Posture::all("posture", m, &q[7..].to_vec(), 10.0)),
    ];
    for (k, t) in tasks.into_iter().enumerate().take(upto) {
        ctrl.push_task(t, k as i32).unwrap();
    }
    ctrl
}

#[test]
fn strict_priority() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    for seed in 0..10 {
        let (q, v) = perturbed(&m, &q0, 100 + seed, 0.05, 0.2);
        for form in [Formulation::Reduced, Formulation::Full] {
            let mut all = build(&m, &q, 5, form);
            let full = all.solve(&q, &v, 0.0).unwrap().clone();
            for k in 1..=5 {
                let mut part = build(&m, &q, k, form);
                let p = part.solve(&q, &v, 0.0).unwrap().clone();
                let name = &p.tasks[k - 1].name;
                let a = full.tasks.iter().find(|t| &t.name == name).unwrap().slack_norm;
                let b = p.tasks[k - 1].slack_norm;
                // Relative 1e-6 (slack norms are in m/s² or rad/s², up to ~1e3 here).
                assert!((a - b).abs() <= 1e-6 * (1.0 + b), "seed {seed} {form:?}: level '{name}' slack {a:.9e} with all levels vs {b:.9e} alone");
            }
            // The foot task is infeasible and reported by name.
            match &full.status {
                Some(SolveStatus::Infeasible(levels)) => assert!(levels.iter().any(|(_, names, _)| names.contains(&"right_foot_up".to_string()))),
                other => panic!("expected an infeasible right_hand level, got {other:?}"),
            }
        }
    }
}

#[test]
fn bad_input() {
    let m = hrp2c();
    let q = hrp2c_standing(&m);
    let v = vec![0.0; m.nv];
    let mut ctrl = Controller::new(m.clone(), ControllerOptions::default());
    // Unknown frames.
    assert!(matches!(ctrl.add_contact(Contact::point("x", "no_such_frame"), 0.0, 0.0), Err(TaskError::UnknownFrame(f)) if f == "no_such_frame"));
    let e = ctrl.push_task(Box::new(Se3::new("hand", "nowhere", SE3::identity(), Gains::critical(1.0))), 1).unwrap_err();
    assert!(e.to_string().contains("nowhere"), "{e}");
    // Wrong dimension.
    let e = ctrl.push_task(Box::new(Posture::new("p", vec!["RARM_JOINT0".into()], vec![0.0, 1.0], vec![1.0], vec![1.0])), 1).unwrap_err();
    assert!(matches!(e, TaskError::WrongDimension { .. }), "{e}");
    let e = ctrl.push_task(Box::new(Posture::new("p", vec!["NOPE".into()], vec![0.0], vec![1.0], vec![1.0])), 1).unwrap_err();
    assert!(e.to_string().contains("NOPE"));
    // Duplicates and unknown names.
    soles(&mut ctrl, 0.24, 0.136, Friction::Unbounded);
    assert!(matches!(ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", 0.1, 0.1), 0.0, 0.0), Err(TaskError::DuplicateContact(_))));
    assert!(matches!(ctrl.remove_contact("ghost", 0.0, 0.0), Err(TaskError::UnknownContact(_))));
    assert!(matches!(ctrl.remove_task("ghost"), Err(TaskError::UnknownTask(_))));
    // NaN state.
    let mut qn = q.clone();
    qn[9] = f64::NAN;
    assert!(matches!(ctrl.solve(&qn, &v, 0.0), Err(TaskError::Rbd(osid_rbd::RbdError::NonFiniteInput { .. }))));
    assert!(ctrl.solve(&q, &v[..10], 0.0).is_err());
    assert!(matches!(ctrl.solve(&q, &v, f64::NAN), Err(TaskError::NonFinite(_))));
    // Invalid contacts.
    assert!(ctrl.add_contact(Contact::point("bad", "r_gripper").with_friction(Friction::Pyramid { mu: -1.0, generators: 4 }), 0.0, 0.0).is_err());
    assert!(ctrl.add_contact(Contact::point("bad", "r_gripper").with_normal(Vector3::zeros()), 0.0, 0.0).is_err());
    // A single point contact cannot span the 6 free-flyer force directions: the (u, ψ)
    // formulation says so with a typed error; the explicit-force variant solves.
    for form in [Formulation::Reduced, Formulation::ReducedExplicitForce, Formulation::Full] {
        let mut c = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
        c.add_contact(Contact::point("toe", "r_sole_fl"), 0.0, 0.0).unwrap();
        c.push_task(Box::new(Posture::all("posture", &m, &q[7..].to_vec(), 10.0)), 1).unwrap();
        let r = c.solve(&q, &v, 0.0);
        match form {
            Formulation::Reduced => assert!(matches!(r, Err(TaskError::RankDeficientContacts { rank: 3 })), "{:?}", r.err()),
            _ => {
                let out = r.unwrap();
                // Balancing on one toe point is dynamically possible only by falling: the
                // posture is infeasible but the dynamics hold (best effort with a status).
                assert!(out.contact_slack < 1e-6);
            }
        }
    }
    // An infeasible task: best-effort result whose status names it.
    let mut c = build(&m, &q, 2, Formulation::Reduced);
    let out = c.solve(&q, &v, 0.0).unwrap();
    match &out.status {
        Some(SolveStatus::Infeasible(l)) => assert_eq!(l[0].1, vec!["right_foot_up".to_string()]),
        s => panic!("{s:?}"),
    }
}

/// `set_level_damping`: a damped level trades a small slack for a smaller step (damped least
/// squares); it is applied to the level of that priority only, and bad values are typed errors.
#[test]
fn level_damping() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    let (q, v) = perturbed(&m, &q0, 7, 0.05, 0.2);
    for form in [Formulation::Reduced, Formulation::Full] {
        let mut strict = build(&m, &q, 5, form);
        let a = strict.solve(&q, &v, 0.0).unwrap().clone();
        let mut damped = build(&m, &q, 5, form);
        damped.set_level_damping(2, 0.5).unwrap();
        assert_eq!(damped.level_damping(2), 0.5);
        assert_eq!(damped.level_damping(3), 0.0);
        let b = damped.solve(&q, &v, 0.0).unwrap().clone();
        let slack = |o: &ControlOutput, n: &str| o.tasks.iter().find(|t| t.name == n).unwrap().slack_norm;
        // Level 1 (right_foot_up, above) is untouched; the CoM level (2) is met exactly when
        // strict and with a slack when damped.
        assert!((slack(&a, "right_foot_up") - slack(&b, "right_foot_up")).abs() <= 1e-9 * (1.0 + slack(&a, "right_foot_up")));
        assert!(slack(&a, "com") < 1e-8, "{form:?}: strict com slack {}", slack(&a, "com"));
        assert!(slack(&b, "com") > 1e-4, "{form:?}: damped com slack {}", slack(&b, "com"));
        let h = damped.last_hierarchy();
        let dampings: Vec<f64> = (0..h.num_levels()).map(|k| h.level(k).damping()).collect();
        assert_eq!(dampings, vec![0.0, 0.0, 0.0, 0.5, 0.0, 0.0], "{form:?}: level dampings {dampings:?}");
        // Removing it restores the strict solution.
        damped.set_level_damping(2, 0.0).unwrap();
        let c = damped.solve(&q, &v, 0.0).unwrap().clone();
        assert!(slack(&c, "com") < 1e-8);
    }
    let mut ctrl = build(&m, &q0, 5, Formulation::Reduced);
    for bad in [f64::NAN, f64::INFINITY, -1.0] {
        assert!(matches!(ctrl.set_level_damping(2, bad), Err(TaskError::InvalidTask { .. })), "{bad}");
    }
}

/// A user task whose rows hold one bad number at `(row, col)` (`col = usize::MAX`: in `lo`).
struct Poisoned {
    rows: usize,
    at: (usize, usize),
    value: f64,
}

impl Task for Poisoned {
    fn name(&self) -> &str {
        "poisoned"
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let nv = ctx.model.nv;
        rows.reset(self.rows, nv);
        for i in 0..self.rows {
            rows.a[(i, 6 + i)] = 1.0;
            rows.set_eq(i, 0.0);
        }
        match self.at {
            (r, usize::MAX) => rows.lo[r] = self.value,
            (r, c) => rows.a[(r, c)] = self.value,
        }
        Ok(())
    }
}

/// NaN in a task's coefficients (anywhere in the matrix, including after the first chunk of
/// eight rows that the assembly's nonzero scan reads at once, and in the remainder rows) or in
/// its bounds is a typed error in every formulation, not a solve on garbage.
#[test]
fn non_finite_task_rows_are_typed_errors() {
    let m = hrp2c();
    let q = hrp2c_standing(&m);
    let v = vec![0.0; m.nv];
    for form in [Formulation::Reduced, Formulation::ReducedExplicitForce, Formulation::Full] {
        for (rows, at) in [(3, (1, 6)), (11, (9, 20)), (11, (7, 0)), (16, (15, 30)), (5, (2, usize::MAX))] {
            let mut c = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
            soles(&mut c, 0.24, 0.136, Friction::Unbounded);
            c.push_task(Box::new(Poisoned { rows, at, value: f64::NAN }), 1).unwrap();
            let r = c.solve(&q, &v, 0.0);
            assert!(matches!(r, Err(TaskError::NonFinite(_))), "{form:?} {rows} rows, NaN at {at:?}: {:?}", r.err());
            // The same controller solves once the task is healthy again.
            c.remove_task("poisoned").unwrap();
            c.push_task(Box::new(Poisoned { rows, at, value: -0.5 }), 1).unwrap();
            assert!(c.solve(&q, &v, 0.0).is_ok(), "{form:?} {rows} rows after the NaN");
        }
    }
}
