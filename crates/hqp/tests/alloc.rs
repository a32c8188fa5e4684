//! No allocation per solve once the shape is fixed (counting global allocator).
use osid_hqp::random::{controller_like, perturb, random_hierarchy, RandomSpec};
use osid_hqp::*;
use rand::SeedableRng;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
static ON: AtomicBool = AtomicBool::new(false);
// Only the test's own thread counts: the harness's threads may allocate at any moment.
thread_local! {
    static SOLVER_THREAD: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}
fn counting() -> bool {
    ON.load(Ordering::Relaxed) && SOLVER_THREAD.try_with(|c| c.get()).unwrap_or(false)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if counting() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, s: usize) -> *mut u8 {
        if counting() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, s) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn solve_does_not_allocate() {
    SOLVER_THREAD.with(|c| c.set(true));
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut hs = vec![controller_like(&mut r, true), controller_like(&mut r, false)];
    let mut spec = RandomSpec::new(20, 5);
    spec.bounds = true;
    hs.push(random_hierarchy(&mut r, &spec));
    let mut wh = random_hierarchy(&mut r, &RandomSpec::new(15, 3));
    wh.set_regularization(Some(&vec![0.5; 15]), Some(&vec![2.0; 15])).unwrap();
    wh.set_damping(1, 0.1).unwrap();
    hs.push(wh);
    for mut h in hs {
        let mut s = ActiveSetSolver::new(&h, Options::default());
        s.solve(&h).unwrap();
        let mut total_iters = 0;
        for _ in 0..20 {
            perturb(&mut h, &mut r, 1e-3);
            ALLOCS.store(0, Ordering::Relaxed);
            ON.store(true, Ordering::Relaxed);
            let it = s.solve(&h).unwrap().iterations;
            ON.store(false, Ordering::Relaxed);
            total_iters += it;
            assert_eq!(ALLOCS.load(Ordering::Relaxed), 0, "solve allocated");
        }
        // a cold solve (warm start reset) must not allocate either
        s.reset_warm_start();
        ALLOCS.store(0, Ordering::Relaxed);
        ON.store(true, Ordering::Relaxed);
        s.solve(&h).unwrap();
        ON.store(false, Ordering::Relaxed);
        assert_eq!(ALLOCS.load(Ordering::Relaxed), 0, "cold solve allocated");
        assert!(total_iters > 0);
    }
}
