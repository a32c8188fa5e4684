//! The native simulator's step allocates nothing of its own once the contact set is steady
//! (hrp2c standing, 8 sole corners, torque and kinematic modes): counted by a global allocator
//! on the test's own thread. Two allocations per step remain, parry's: its half-space manifold
//! update (`contact_manifolds_halfspace_pfm`) moves the old contact points out of the manifold
//! to match them, so each sole's manifold gets a new points vector (256 bytes) every call. A step
//! whose contact count changes also resizes the contact problem's matrices.
mod common;
use common::*;
use osid_sim::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

struct ArmedCounter;
static COUNT: AtomicU64 = AtomicU64::new(0);
thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if ARMED.try_with(Cell::get).unwrap_or(false) {
        COUNT.fetch_add(1, Ordering::Relaxed);
    }
}

#[rustfmt::skip]
unsafe impl GlobalAlloc for ArmedCounter {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 { note(); unsafe { System.alloc(l) } }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 { note(); unsafe { System.realloc(p, l, n) } }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) { unsafe { System.dealloc(p, l) } }
}

#[global_allocator]
static GLOBAL: ArmedCounter = ArmedCounter;

fn counted(f: impl FnOnce()) -> u64 {
    let start = COUNT.load(Ordering::Relaxed);
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    COUNT.load(Ordering::Relaxed) - start
}

#[test]
fn a_steady_standing_step_allocates_only_parrys_manifold_points() {
    let model = hrp2c(true);
    let q0 = hrp2c_standing_q(&model);
    for mode in [ControlMode::Torque, ControlMode::Kinematic] {
        let opts = SimOptions { mode: mode.clone(), ..SimOptions::default() };
        let mut sim = Simulator::new(model.clone(), &Scene::flat(0.8), opts).unwrap();
        sim.set_state(&q0, &vec![0.0; model.nv]).unwrap();
        let mut pd = Pd::new(&model, &q0);
        let (mut q, mut v) = (q0.clone(), vec![0.0; model.nv]);
        let mut u = vec![0.0; sim.n_actuated()];
        // The test's PD allocates (its zero vectors); only the steps are counted.
        let mut n = 0;
        let mut step = |sim: &mut Simulator, u: &mut Vec<f64>, count: bool| {
            if mode == ControlMode::Torque {
                pd.torque(&q, &v, u);
            }
            let made = counted(|| {
                sim.step(u).unwrap();
            });
            n += if count { made } else { 0 };
            q.copy_from_slice(sim.q());
            v.copy_from_slice(sim.v());
        };
        for _ in 0..500 {
            step(&mut sim, &mut u, false);
        }
        let contacts = sim.contacts().len();
        for _ in 0..200 {
            step(&mut sim, &mut u, true);
        }
        assert_eq!(sim.contacts().len(), contacts, "{mode:?}: the contact set changed");
        assert_eq!(contacts, 8, "{mode:?}");
        // Parry's one per sole manifold and step (module documentation), nothing else.
        assert!(n <= 2 * 200, "{mode:?}: {n} allocations in 200 steps");
    }
}
