//! A controller tick allocates nothing in steady state (same contact set and stack as the
//! previous tick), for every formulation; a changed stack may allocate on the tick it changes.
//! Counted by a global allocator on the test's own thread.
mod common;
use common::*;
use nalgebra::Vector3;
use osid_rbd::SE3;
use osid_tasks::tasks::*;
use osid_tasks::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;
fn allocs() -> u64 {
    ALLOCS.with(|c| c.get())
}

#[test]
fn steady_state_ticks_do_not_allocate() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    for form in [Formulation::Reduced, Formulation::Full, Formulation::ReducedExplicitForce] {
        let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
        soles(&mut ctrl, 0.24, 0.136, Friction::Pyramid { mu: 0.7, generators: 4 });
        let mut d = m.create_data();
        osid_rbd::forward_kinematics(&m, &mut d, &q0).unwrap();
        let com = osid_rbd::center_of_mass(&m, &mut d, &q0, None, None).unwrap();
        let hand = osid_rbd::frame_placement(&m, &d, m.frame_id("r_gripper").unwrap());
        let cam = osid_rbd::frame_placement(&m, &d, m.frame_id("head_camera").unwrap());
        ctrl.push_task(Box::new(JointPositionLimits::new("limits")), 0).unwrap();
        // The legs' pairs are near (within the 10 cm influence) on every tick.
        ctrl.push_task(Box::new(SelfCollision::new("self_collision", &m, &q0, 3, 0.01, 0.1).unwrap()), 0).unwrap();
        ctrl.push_task(Box::new(JointVelocityLimits::new("vlimits")), 1).unwrap();
        ctrl.push_task(Box::new(Com::new("com", com + Vector3::new(0.02, 0.0, -0.01), Gains::critical(20.0))), 2).unwrap();
        let target = SE3::new(hand.rotation, hand.translation + Vector3::new(0.1, 0.0, 0.1));
        ctrl.push_task(Box::new(Se3::new("hand", "r_gripper", target, Gains::critical(30.0)).with_mask([true, true, true, false, false, false])), 3).unwrap();
        ctrl.push_task(Box::new(Gaze::new("gaze", "head_camera", cam.act_point(&Vector3::new(0.1, 0.1, 1.0)), Gains::critical(12.0))), 4).unwrap();
        ctrl.push_task(Box::new(TorqueLimits::new("torques")), 5).unwrap();
        // An infeasible lowest level (posture far away): the status lists it every tick.
        let far: Vec<f64> = q0[7..].iter().map(|x| x + 0.5).collect();
        ctrl.push_task(Box::new(Posture::all("posture", &m, &far, 10.0)), 6).unwrap();
        ctrl.push_task(Box::new(ForceRegularization::new("forces")), 7).unwrap();
        let (mut q, mut v) = (q0.clone(), vec![0.0; m.nv]);
        let mut dq = vec![0.0; m.nv];
        let mut q2 = vec![0.0; m.nq];
        let dt = 1e-3;
        let mut counted = 0;
        for k in 0..300 {
            if k == 150 {
                // A shape change: allowed to allocate on this tick, not after.
                ctrl.remove_task("gaze").unwrap();
            }
            let a0 = allocs();
            let out = ctrl.solve(&q, &v, k as f64 * dt).unwrap();
            let a1 = allocs();
            if (20..150).contains(&k) || k >= 170 {
                assert_eq!(a1 - a0, 0, "{form:?}: tick {k} allocated {} times", a1 - a0);
                counted += 1;
            }
            if k == 100 {
                assert!(matches!(out.status, Some(SolveStatus::Infeasible(_))), "{form:?}: the posture should be infeasible");
            }
            for i in 0..m.nv {
                v[i] += out.qdd[i] * dt;
                dq[i] = v[i] * dt;
            }
            osid_rbd::integrate(&m, &q, &dq, &mut q2).unwrap();
            std::mem::swap(&mut q, &mut q2);
        }
        assert!(counted > 200);
    }
}

#[test]
fn kinematic_steps_do_not_allocate() {
    let m = hrp2c();
    let mut q = hrp2c_standing(&m);
    let mut k = Kinematic::new(m.clone(), KinematicOptions { velocity_limits: Some(0.5), ..Default::default() }).unwrap();
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
    for f in ["r_sole", "l_sole"] {
        k.push_task(Box::new(Se3::new(f, f, osid_rbd::frame_placement(&m, &d, m.frame_id(f).unwrap()), Gains::critical(1.0))), 0).unwrap();
    }
    let com = osid_rbd::center_of_mass(&m, &mut d, &q, None, None).unwrap();
    k.push_task(Box::new(Com::new("com", com + Vector3::new(0.02, 0.0, -0.02), Gains::critical(1.0)).with_mask([true, true, false])), 1).unwrap();
    let hand = osid_rbd::frame_placement(&m, &d, m.frame_id("r_wrist").unwrap());
    k.push_task(Box::new(Se3::new("hand", "r_wrist", SE3::new(hand.rotation, hand.translation + Vector3::new(1.5, 0.0, 0.4)), Gains::critical(1.0))), 2).unwrap();
    let far: Vec<f64> = q[7..].iter().map(|x| x + 0.5).collect();
    k.push_task(Box::new(Posture::all("posture", &m, &far, 1.0)), 3).unwrap();
    // The hand stays out of reach: the list of infeasible levels keeps its names (a level that
    // turns feasible may reallocate a name's string once, as in the controller).
    for s in 0..100 {
        let a0 = allocs();
        let out = k.step(&mut q, 0.0).unwrap();
        let a1 = allocs();
        if s >= 5 {
            assert_eq!(a1 - a0, 0, "kinematic step {s} allocated {} times", a1 - a0);
            assert!(matches!(out.status, Some(SolveStatus::Infeasible(_))), "the far posture and hand should be infeasible");
        }
    }
}
