//! No allocation per tick once the walker is built: the ticks of whole periods (the hierarchy
//! update, the warm-started solve, the plan, the reference, the events) while walking,
//! turning, stopping and standing (counting global allocator).
mod common;
use common::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

static ALLOCS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, s: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, s) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ticks_do_not_allocate() {
    use osid_walking::{ObjectiveForm, WarmStart};
    let setups = [(ObjectiveForm::Stacked, WarmStart::Shifted), (ObjectiveForm::Stacked, WarmStart::Unshifted), (ObjectiveForm::Stacked, WarmStart::Cold), (ObjectiveForm::Factored, WarmStart::Shifted), (ObjectiveForm::Factored, WarmStart::Unshifted), (ObjectiveForm::Factored, WarmStart::Cold)];
    for (form, mode) in setups {
        let mut w = standing_walker();
        w.set_objective_form(form).unwrap();
        w.set_warm_start(mode);
        let mut events = 0;
        for period in 0..115 {
            w.set_command(scripted_command(period)).unwrap();
            COUNTING.with(|c| c.set(true));
            for _ in 0..100 {
                w.tick(0.001).unwrap();
                events += w.drain_events().count();
            }
            COUNTING.with(|c| c.set(false));
            assert_eq!(ALLOCS.load(Ordering::Relaxed), 0, "{form:?}, {mode:?}: period {period} allocated");
        }
        assert!(events > 20);
    }
}
