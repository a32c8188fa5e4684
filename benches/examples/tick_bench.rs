//! Per-tick controller time on two hrp2c stacks, reduced and full, closed loop by kinematic
//! integration at 1 kHz (the same state sequence for both formulations):
//!
//! * `reach`: the stack of `scenarios/reach.toml` — two planar feet (μ = 0.7, 4-generator
//!   pyramids), joint position and velocity limits, CoM, right-hand position (min-jerk line),
//!   a gaze following the hand, posture;
//! * `armchair`: four planar contacts (2 soles, 2 gripper patches), joint position and velocity
//!   limits, hand SE3, gaze, waist (height + pitch), posture (`osid_benches::stacks::hrp2c_armchair`,
//!   the stack of `benches/benches/tasks.rs`).
//!
//! Prints, per stack and formulation, the median / p99 / max of `Timings::total_us` and the
//! per-phase medians over the measured ticks, and the heap allocations per tick (a counting
//! global allocator on the calling thread).
//!
//! ```sh
//! CARGO_TARGET_DIR=/work/target-perf cargo run --release -p osid-benches --example tick_bench [ticks] [reach|armchair|all] [reduced|full]
//! ```
//! With `TICK_DUMP=file`, every measured tick's `q̈`, `τ`, `f` are written to `file` (text, one
//! line per tick) to compare two builds.
use nalgebra::Vector3;
use osid_rbd::{Model, SE3};
use osid_tasks::{tasks::*, *};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::Write;
use osid_benches::stacks;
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


/// The reach stack; the gaze is pushed after `gaze_after` ticks (the hand must be in view).
fn reach(m: &Arc<Model>, form: Formulation) -> (Controller, Vec<f64>) {
    let q = stacks::hrp2c_initial_q(m);
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
    let pyr = Friction::Pyramid { mu: 0.7, generators: 4 };
    ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", 0.24, 0.136).with_friction(pyr), 0.0, 0.0).unwrap();
    ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", 0.24, 0.136).with_friction(pyr), 0.0, 0.0).unwrap();
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, &q).unwrap();
    let com = osid_rbd::center_of_mass(m, &mut d, &q, None, None).unwrap();
    let hand = osid_rbd::frame_placement(m, &d, m.frame_id("r_gripper").unwrap());
    ctrl.push_task(Box::new(JointPositionLimits::new("joint_limits")), 0).unwrap();
    ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
    ctrl.push_task(Box::new(Com::new("com", com, Gains::critical(20.0))), 2).unwrap();
    let target = SE3::new(hand.rotation, Vector3::new(0.40, -0.25, 1.05));
    let se3 = Se3::new("hand", "r_gripper", target, Gains::critical(30.0)).with_mask([true, true, true, false, false, false]).with_min_jerk(hand.translation, 0.0, 2.0);
    ctrl.push_task(Box::new(se3), 3).unwrap();
    let names = m.actuated_joint_names();
    let target: Vec<f64> = names.iter().map(|n| q[m.idx_q[m.joint_id(n).unwrap()]]).collect();
    let n = names.len();
    ctrl.push_task(Box::new(Posture::new("posture", names, target, vec![10.0; n], vec![2.0 * 10f64.sqrt(); n])), 6).unwrap();
    (ctrl, q)
}

fn armchair(m: &Arc<Model>, form: Formulation) -> (Controller, Vec<f64>) {
    let q = stacks::hrp2c_armchair_q(m);
    (stacks::hrp2c_armchair(m, &q, form), q)
}

struct Run {
    /// Ticks that rebuild the hierarchy: the first one and the one pushing the gaze (µs).
    first: f64,
    change: Option<f64>,
    total: Vec<f64>,
    phases: Vec<[f64; 7]>,
    allocs: u64,
    ticks: usize,
    n: usize,
    iters: Vec<usize>,
}

fn run(m: &Arc<Model>, mut ctrl: Controller, mut q: Vec<f64>, warm: usize, ticks: usize, gaze_at: Option<usize>, mut dump: Option<&mut dyn std::io::Write>, tag: &str) -> Run {
    let dt = 1e-3;
    let nv = m.nv;
    let mut v = vec![0.0; nv];
    let mut q2 = vec![0.0; m.nq];
    let mut dq = vec![0.0; nv];
    let mut r = Run { first: 0.0, change: None, total: Vec::with_capacity(ticks), phases: Vec::with_capacity(ticks), allocs: 0, ticks, n: 0, iters: Vec::with_capacity(ticks) };
    for k in 0..warm + ticks {
        if Some(k) == gaze_at {
            ctrl.push_task(Box::new(Gaze::following("gaze", "head_camera", "r_gripper", Gains::critical(12.0))), 4).unwrap();
        }
        let a0 = allocs();
        let o = ctrl.solve(&q, &v, k as f64 * dt).expect("solve");
        let a1 = allocs();
        if k == 0 {
            r.first = o.timings.total_us;
        }
        if Some(k) == gaze_at {
            r.change = Some(o.timings.total_us);
        }
        for i in 0..nv {
            v[i] += o.qdd[i] * dt;
            dq[i] = v[i] * dt;
        }
        osid_rbd::integrate(m, &q, &dq, &mut q2).unwrap();
        std::mem::swap(&mut q, &mut q2);
        if k >= warm {
            let t = o.timings;
            r.total.push(t.total_us);
            r.phases.push([t.rbd_us, t.contacts_us, t.maps_us, t.tasks_us, t.assembly_us, t.formulation_us, t.solve_us]);
            r.allocs += a1 - a0;
            r.n = o.n_variables;
            r.iters.push(o.iterations);
            if let Some(w) = dump.as_mut() {
                let mut line = format!("{tag} {k}");
                for x in o.qdd.iter().chain(o.tau.iter()).chain(o.f.iter()) {
                    line.push_str(&format!(" {x:e}"));
                }
                writeln!(w, "{line}").unwrap();
            }
        }
    }
    r
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(|a, b| a.partial_cmp(b).unwrap());
    x[x.len() / 2]
}

fn main() {
    let ticks: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(3000);
    let m = stacks::hrp2c_model();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average: {}", load.split_whitespace().take(3).collect::<Vec<_>>().join(" "));
    let mut dump = std::env::var("TICK_DUMP").ok().map(|p| std::io::BufWriter::new(std::fs::File::create(p).unwrap()));
    // Optional filters: `tick_bench [ticks] [reach|armchair] [reduced|full]`.
    let only_stack = std::env::args().nth(2);
    let only_form = std::env::args().nth(3);
    for stack in ["reach", "armchair"] {
        if only_stack.as_deref().is_some_and(|s| s != stack && s != "all") {
            continue;
        }
        for form in [Formulation::Reduced, Formulation::Full] {
            if only_form.as_deref().is_some_and(|f| f.parse::<Formulation>().ok() != Some(form)) {
                continue;
            }
            let (ctrl, q) = if stack == "reach" { reach(&m, form) } else { armchair(&m, form) };
            // reach: gaze added at t = 1.2 s (hand in view), measured from t = 1.4 s.
            let (warm, gaze) = if stack == "reach" { (1400, Some(1200)) } else { (200, None) };
            let tag = format!("{stack}/{form:?}");
            let r = run(&m, ctrl, q, warm, ticks, gaze, dump.as_mut().map(|w| w as &mut dyn std::io::Write), &tag);
            let mut s = r.total.clone();
            s.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let ph: Vec<f64> = (0..7).map(|i| median(r.phases.iter().map(|p| p[i]).collect())).collect();
            let mut it = r.iters.clone();
            it.sort_unstable();
            println!(
                "{stack:<9} {:<8} n = {:>2}  tick median {:>6.1} µs  p99 {:>6.1}  p99.9 {:>7.1}  max {:>7.1}  (> 500 µs: {})  | medians: rbd {:.1} contacts {:.1} maps {:.1} tasks {:.1} assembly {:.1} (formulation {:.1}) solve {:.1}  | iters median {} max {}  | allocs/tick {:.1}  | first tick {:.0} µs{}",
                format!("{form:?}"),
                r.n,
                s[s.len() / 2],
                s[s.len() * 99 / 100],
                s[s.len() * 999 / 1000],
                s[s.len() - 1],
                s.iter().filter(|t| **t > 500.0).count(),
                ph[0], ph[1], ph[2], ph[3], ph[4], ph[5], ph[6],
                it[it.len() / 2],
                it[it.len() - 1],
                r.allocs as f64 / r.ticks as f64,
                r.first,
                r.change.map(|c| format!(", gaze-push tick {c:.0} µs")).unwrap_or_default()
            );
        }
    }
}
