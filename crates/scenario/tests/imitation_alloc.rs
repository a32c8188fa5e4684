//! The imitation stack's tick (the reference q*(t), the posture, followed and CoM targets) and
//! the servo allocate nothing: it is on the per-tick control path. Counted by a global
//! allocator on the test's own thread, over ticks of the blend, the clip and the held frame.
mod common;
use common::*;
use osid_scenario::{build, imitation::ImitationStack};
use osid_tasks::{Controller, ControllerOptions};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Arc;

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
fn the_imitation_tick_does_not_allocate() {
    let text = std::fs::read_to_string(root().join("scenarios/replay_02_05.toml")).unwrap().replace("\"../", "\"");
    let sc = parse(&text.replace("track = [", "follow = [{ task = \"hand\", frame = \"RARM_JOINT5\" }]\ncom = { task = \"com\", box = [0.03, 0.04] }\ntrack = [")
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
    let before = allocs();
    assert!(before > 0, "the counter counts (building the stack allocates)");
    for k in 1..7000 {
        let t = k as f64 * 1e-3;
        stack.tick(&mut ctrl, t, &q0).unwrap();
        assert!(stack.servo(&q0, &v, &mut tau));
    }
    assert_eq!(allocs() - before, 0, "allocations in 7 s of imitation ticks");
}
