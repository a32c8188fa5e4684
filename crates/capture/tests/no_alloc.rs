//! The control path (`frame()` + fill + `submit()`) does not allocate in steady state.
//!
//! A counting global allocator counts allocations made by the thread that has its thread-local
//! flag set (the submitting thread only: the writer thread encodes, compresses and allocates as
//! it likes).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::*;
use osid_capture::{Recorder, RecorderOptions};

struct Counting;

// Both the flag and the count are per thread: the test harness runs tests in parallel, and a
// global count would add another test's allocations to this one's.
thread_local! {
    static COUNT_HERE: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn counted() {
    if COUNT_HERE.try_with(|c| c.get()).unwrap_or(false) {
        let _ = ALLOCS.try_with(|n| n.set(n.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        counted();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count_allocs<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCS.with(|n| n.get());
    COUNT_HERE.with(|c| c.set(true));
    let r = f();
    COUNT_HERE.with(|c| c.set(false));
    (r, ALLOCS.with(|n| n.get()) - before)
}

#[test]
fn the_counter_counts() {
    let (v, n) = count_allocs(|| vec![1u8; 10]);
    assert_eq!((v.len(), n), (10, 1));
}

/// Returns (allocations while measuring, ticks accepted while measuring, ticks dropped while
/// measuring). `pace`: minimum time between ticks (busy wait, like a real-time loop).
fn steady_state(
    options: RecorderOptions,
    warmup: usize,
    measured: usize,
    pace: std::time::Duration,
) -> (usize, u64, u64) {
    let path = temp_path("noalloc");
    let need_cap = options.queue_capacity;
    let mut rec = Recorder::create(&path, layout(), options).unwrap();
    let mut k = 0;
    // Warm-up: every frame of the pool (queue_capacity + 2 of them) is filled at least once, so
    // its vectors, strings and spare records reach their working sizes. The pool is FIFO, so
    // that takes queue_capacity + 2 accepted ticks; in non-blocking mode under load the writer
    // thread may accept few, so warm up until enough were accepted (3000 ticks at least).
    let need = 2 * (need_cap as u64 + 2);
    let mut accepted_warm = 0u64;
    let started = std::time::Instant::now();
    while k < warmup || accepted_warm < need {
        let mut f = rec.frame();
        fill(&mut f, k, 1e-3);
        if rec.submit(f).unwrap() {
            accepted_warm += 1;
        }
        k += 1;
        assert!(
            started.elapsed() < std::time::Duration::from_secs(60),
            "warm-up: the writer thread accepted only {accepted_warm} ticks in 60 s"
        );
    }
    let dropped_before = rec.dropped();
    let (accepted, n) = count_allocs(|| {
        let mut accepted = 0u64;
        let mut next = std::time::Instant::now();
        for _ in 0..measured {
            while std::time::Instant::now() < next {
                std::hint::spin_loop();
            }
            next += pace;
            let mut f = rec.frame();
            fill(&mut f, k, 1e-3);
            if rec.submit(f).unwrap() {
                accepted += 1;
            }
            k += 1;
        }
        accepted
    });
    let dropped = rec.dropped() - dropped_before;
    let stats = rec.finish().unwrap();
    assert_eq!(stats.ticks + stats.dropped, (k) as u64);
    std::fs::remove_file(&path).unwrap();
    (n, accepted, dropped)
}

#[test]
fn control_path_does_not_allocate_blocking() {
    // A small queue: the producer (cheap fill) outruns the writer thread, so the queue is full
    // during warm-up and every frame in circulation exists before the measurement.
    let options = RecorderOptions {
        queue_capacity: 8,
        ..Default::default()
    };
    let (n, accepted, dropped) = steady_state(options, 3000, 3000, std::time::Duration::ZERO);
    assert_eq!((accepted, dropped), (3000, 0));
    assert_eq!(n, 0, "allocations on the submitting thread in steady state");
}

#[test]
fn control_path_does_not_allocate_dropping() {
    let options = RecorderOptions {
        queue_capacity: 8,
        block_when_full: false,
        ..Default::default()
    };
    // Paced at 10 µs per tick, faster than the writer: some ticks are queued (their frames come
    // back through the pool), others dropped (their frames are reused at once).
    let pace = std::time::Duration::from_micros(10);
    let (n, accepted, dropped) = steady_state(options, 3000, 3000, pace);
    assert!(
        accepted > 0,
        "some ticks must be queued while measuring ({dropped} dropped)"
    );
    assert_eq!(
        n, 0,
        "allocations on the submitting thread in steady state (non-blocking)"
    );
    eprintln!("non-blocking: {accepted} queued, {dropped} dropped, no allocation");
}
