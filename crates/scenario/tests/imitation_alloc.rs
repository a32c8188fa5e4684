//! The imitation stack's tick (the reference q*(t), the posture, a relative and scaled followed
//! task, the turned support and the CoM targets) and the servo allocate nothing: it is on the
//! per-tick control path. Counted by a global allocator on the test's own thread, over ticks of
//! the blend, the clip and the held frame.
mod common;
use common::*;
use osid_scenario::{build, imitation::ImitationStack};
use osid_tasks::{Controller, ControllerOptions};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Counts the allocations made on a thread while it is armed.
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

// The system allocator, each allocation noted.
#[rustfmt::skip]
unsafe impl GlobalAlloc for ArmedCounter {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 { note(); unsafe { System.alloc(l) } }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 { note(); unsafe { System.realloc(p, l, n) } }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) { unsafe { System.dealloc(p, l) } }
}

#[global_allocator]
static GLOBAL: ArmedCounter = ArmedCounter;

/// The allocations `f` makes on this thread.
fn counted(f: impl FnOnce()) -> u64 {
    let start = COUNT.load(Ordering::Relaxed);
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    COUNT.load(Ordering::Relaxed) - start
}

#[test]
fn the_imitation_tick_does_not_allocate() {
    let text = std::fs::read_to_string(root().join("scenarios/replay_02_05.toml")).unwrap().replace("\"../", "\"");
    let sc = parse(&text.replace("track = [", "follow = [{ task = \"hand\", frame = \"RARM_JOINT5\", relative = true, scale = 0.5 }]\ncom = { task = \"com\", box = [0.03, 0.04] }\nsupport_yaw = true\ntrack = [")
        .replace("[[tasks]]\nname = \"posture\"", "[[tasks]]\nname = \"com\"\ntype = \"com\"\nlevel = 1\n\n[[tasks]]\nname = \"hand\"\ntype = \"se3\"\nlevel = 2\nframe = \"RARM_JOINT5\"\nmask = [\"x\", \"y\", \"z\"]\n\n[[tasks]]\nname = \"posture\""))
    .unwrap();
    let model = Arc::new(build::load_model(&sc).unwrap());
    let q0 = build::initial_q(&sc, &model).unwrap();
    let mut ctrl = Controller::new(model.clone(), ControllerOptions::default());
    for t in &sc.spec.tasks {
        ctrl.push_task(build::task(&sc, &model, &q0, t, 0.0).unwrap(), t.level).unwrap();
    }
    let mut stack = ImitationStack::new(&sc, &model, &q0, &mut ctrl).unwrap().unwrap();
    let (v, mut tau) = (vec![0.0; model.nv], vec![0.0; model.n_actuated()]);
    // The first tick sets the followed task's ramp start (once).
    stack.tick(&mut ctrl, 0.0, &q0).unwrap();
    assert!(counted(|| drop(vec![0u8; 16])) > 0, "the counter counts");
    let n = counted(|| {
        for k in 1..7000 {
            let t = k as f64 * 1e-3;
            stack.tick(&mut ctrl, t, &q0).unwrap();
            assert!(stack.servo(&q0, &v, &mut tau));
        }
    });
    assert_eq!(n, 0, "allocations in 7 s of imitation ticks");
}
