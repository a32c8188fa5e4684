//! The fusion worker (§4.4.3, off the control thread): the control side's request and join
//! allocate nothing, and the maps it publishes are the maps the same frames fused on the caller's
//! thread give (the noise is seeded in the worker: runs are repeatable).
mod common;
use osid_vision::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts the allocations of the threads that set `COUNTING` (the test's, not the worker's).
struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local!(static COUNTING: Cell<bool> = const { Cell::new(false) });
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(COUNTING.get() as usize, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn request_and_join_allocate_nothing_and_publish_the_fused_map() {
    let setup = CorridorSetup::hrp2c_rough_walk(&common::root(), Some(1)).unwrap();
    let poses = setup.camera_poses(8).unwrap();
    let reference = setup.fuse(&poses, 7).unwrap();
    let (mut worker, mut map) = FusionWorker::spawn(CorridorSetup::hrp2c_rough_walk(&common::root(), Some(1)).unwrap(), 7).unwrap();
    assert_eq!(map.coverage(), 0.0);
    // The first join sets up the thread's channel context; from the second on, nothing.
    worker.request(&poses[0]).unwrap();
    worker.join(&mut map).unwrap();
    COUNTING.set(true);
    for p in &poses[1..] {
        worker.request(p).unwrap();
        worker.join(&mut map).unwrap();
    }
    COUNTING.set(false);
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0);
    assert_eq!(worker.frames, poses.len());
    let mut expected = map.clone();
    expected.resample(&reference);
    assert_eq!(map, expected);
    assert!(map.coverage() > 0.5, "{}", map.coverage());
    // Nothing in flight: a join returns at once, the map unchanged.
    worker.join(&mut map).unwrap();
    assert_eq!(map, expected);
}

#[test]
fn too_many_unjoined_frames_are_an_error() {
    let (mut worker, _) = FusionWorker::spawn(CorridorSetup::hrp2c_rough_walk(&common::root(), Some(1)).unwrap(), 7).unwrap();
    let pose = common::looking_down(1.0, 0.0, 1.0);
    let errs = (0..8).filter(|_| worker.request(&pose).is_err()).count();
    assert_eq!((errs, worker.in_flight()), (8 - osid_vision::worker::QUEUE, osid_vision::worker::QUEUE));
}
