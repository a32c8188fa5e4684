//! Per-tick controller time of the TALOS stand-and-reach stack of `benches/benches/tasks.rs`
//! (`talos_stand_reach/{reduced,full}`), printed as JSON for `benches/compare_tsid.py`. With
//! `--robot romeo`, the same stack on Romeo (`osid_benches::stacks::ROMEO`: nv 61, its soles, the
//! right wrist, armature 0.01 on the actuated dofs); the JSON carries the feet, corners, hand
//! frame and armature, so that the TSID side builds the same problem.
//!
//! The stack is the bench's (`osid_benches::stacks::talos_stand_reach`, shared): TALOS
//! `talos_reduced.urdf` with a free-flyer, knees bent (leg 3/4/5 = −0.4/0.8/−0.4, arm 4 = −0.8),
//! the right sole on the ground; two planar feet (the sole corners x −0.111…0.100 m,
//! y ±0.062 m, μ = 0.3 4-generator pyramids); then 5 strict levels: joint position limits, joint
//! velocity limits, CoM (kp 30), right-hand SE3 on `gripper_right_base_link` following a 1 Hz,
//! 5 cm sinusoid along world y with feed-forward velocity and acceleration (kp 50), posture on all
//! joints (kp 10); gains critically damped. Closed loop by kinematic integration at 1 kHz
//! (`v += q̈ dt`, `q = integrate(q, v dt)`), `warmup` ticks, then `ticks` measured ticks.
//!
//! Time per tick: `Timings::total_us` (measured inside `Controller::solve`: rigid-body
//! quantities + formulation + solve + the recovery of q̈, τ, f), and the wall time of the
//! `solve` call around it. The JSON also carries what `compare_tsid.py` needs to build the same
//! problem in TSID and to check that it is the same: the URDF path, q0 by joint name, the mass,
//! the initial CoM and hand placement, and per formulation sanity figures (hand tracking error,
//! Σ f_z against m g, the tangential/normal force ratios, the solve statuses: the posture, last,
//! is met in least squares by design; `ticks_not_optimal` counts the ticks where any other level
//! is infeasible or the iteration cap is hit).
//!
//! ```sh
//! OSID_ERD_DIR=<site-packages>/cmeel.prefix/share/example-robot-data/robots \
//!   cargo run --release -p osid-benches --example talos_tick -- [--ticks 2000] [--warmup 1000] [--form reduced|full|reduced_explicit_force|all] [--record SEQ.bin]
//! ```
//! `--record SEQ.bin` writes every measured tick's hierarchy (of the first formulation run) in
//! the format of `crates/hqp/examples/replay.rs`, which replays it through a warm solver.
use osid_rbd::Model;
use osid_tasks::*;
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

use osid_benches::stacks::{ROMEO, StandReach, TALOS, TALOS_AMPLITUDE as AMPLITUDE};

fn pct(s: &[f64], p: f64) -> f64 {
    // Nearest rank on sorted data (p in [0, 1]); the same rule as compare_tsid.py.
    let i = ((p * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1;
    s[i]
}

fn vec_json(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.17e}")).collect();
    format!("[{}]", items.join(", "))
}

fn stats_json(x: &[f64]) -> String {
    let mut s = x.to_vec();
    s.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    format!("{{\"median\": {:.3}, \"p99\": {:.3}, \"max\": {:.3}, \"min\": {:.3}, \"mean\": {:.3}}}", pct(&s, 0.5), pct(&s, 0.99), s[s.len() - 1], s[0], mean)
}

fn run(bench: &StandReach, m: &Arc<Model>, q0: &[f64], form: Formulation, warmup: usize, ticks: usize, hand_y0: f64, mut rec: Option<&mut Vec<u8>>) -> String {
    let dt = 1e-3;
    let mut ctrl = bench.controller(m, q0, form);
    let mut q = q0.to_vec();
    let mut v = vec![0.0; m.nv];
    let mut q2 = vec![0.0; m.nq];
    let mut dq = vec![0.0; m.nv];
    let mg = m.total_mass() * 9.81;
    let (mut total, mut call, mut rbd, mut formulation, mut solve, mut iters) = (vec![], vec![], vec![], vec![], vec![], vec![]);
    let (mut contacts_us, mut maps_us, mut tasks_us, mut assembly_us) = (vec![], vec![], vec![], vec![]);
    let mut infeasible = std::collections::BTreeMap::<String, usize>::new();
    let (mut hand_err, mut hand_y, mut fz, mut t_over_n, mut l1_over_n, mut not_optimal, mut n_var) = (vec![], vec![], vec![], 0.0f64, 0.0f64, 0usize, 0usize);
    for k in 0..warmup + ticks {
        let t = k as f64 * dt;
        let c0 = Instant::now();
        let o = ctrl.solve(&q, &v, t).expect("solve");
        let c1 = c0.elapsed().as_secs_f64() * 1e6;
        for i in 0..m.nv {
            v[i] += o.qdd[i] * dt;
            dq[i] = v[i] * dt;
        }
        if k >= warmup {
            total.push(o.timings.total_us);
            call.push(c1);
            rbd.push(o.timings.rbd_us);
            formulation.push(o.timings.formulation_us);
            contacts_us.push(o.timings.contacts_us);
            maps_us.push(o.timings.maps_us);
            tasks_us.push(o.timings.tasks_us);
            assembly_us.push(o.timings.assembly_us);
            solve.push(o.timings.solve_us);
            iters.push(o.iterations as f64);
            n_var = o.n_variables;
            // The posture (the last level, 32 rows under 3 + 6 task rows) is met in least squares
            // by design; any other infeasible level, or the iteration cap, is counted.
            match &o.status {
                Some(SolveStatus::Optimal) => {}
                Some(SolveStatus::Infeasible(levels)) => {
                    for (_, names, _) in levels {
                        for n in names {
                            *infeasible.entry(n.clone()).or_insert(0usize) += 1;
                        }
                    }
                    if levels.iter().any(|(_, names, _)| names.iter().any(|n| n != "posture")) {
                        not_optimal += 1;
                    }
                }
                _ => not_optimal += 1,
            }
            // The hand task's error at this tick's state, e = p − p*(t) (world axes).
            let e = &o.tasks.iter().find(|r| r.name == "right_hand").unwrap().error;
            hand_err.push((e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt());
            hand_y.push(e[1] + hand_y0 + AMPLITUDE * (std::f64::consts::TAU * t).sin());
            fz.push(o.contacts.iter().map(|c| c.force.z).sum::<f64>());
            for c in &o.contacts {
                for f in &c.forces {
                    if f.z > 1e-6 {
                        t_over_n = t_over_n.max(f.x.abs().max(f.y.abs()) / f.z);
                        l1_over_n = l1_over_n.max((f.x.abs() + f.y.abs()) / f.z);
                    }
                }
            }
        }
        if k >= warmup {
            if let Some(buf) = rec.as_deref_mut() {
                osid_hqp::record::write(ctrl.last_hierarchy(), buf);
            }
        }
        osid_rbd::integrate(m, &q, &dq, &mut q2).unwrap();
        std::mem::swap(&mut q, &mut q2);
    }
    let ymax = hand_y.iter().cloned().fold(f64::MIN, f64::max);
    let ymin = hand_y.iter().cloned().fold(f64::MAX, f64::min);
    let mut it = iters.clone();
    it.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut s = String::new();
    write!(
        s,
        "{{\"n_variables\": {n_var}, \"levels\": {{\"contacts_and_dynamics\": 1, \"tasks\": 5}}, \"total_us\": {}, \"call_us\": {}, \"rbd_us\": {}, \"formulation_us\": {}, \"formulation_parts_us\": {{\"contacts\": {}, \"maps\": {}, \"tasks\": {}, \"assembly\": {}}}, \"solve_us\": {}, \"iterations\": {{\"median\": {}, \"max\": {}}}, \"sanity\": {{\"hand_err_max_m\": {:.6e}, \"hand_err_median_m\": {:.6e}, \"hand_y_half_range_m\": {:.6}, \"fz_sum\": {}, \"mg\": {:.6}, \"max_tangential_over_normal\": {:.6}, \"max_l1_tangential_over_normal\": {:.6}, \"ticks_not_optimal\": {not_optimal}, \"ticks_infeasible_by_task\": {{{}}}, \"final_q\": {}}}}}",
        stats_json(&total),
        stats_json(&call),
        stats_json(&rbd),
        stats_json(&formulation),
        stats_json(&contacts_us),
        stats_json(&maps_us),
        stats_json(&tasks_us),
        stats_json(&assembly_us),
        stats_json(&solve),
        pct(&it, 0.5),
        it[it.len() - 1],
        hand_err.iter().cloned().fold(0.0, f64::max),
        { let mut h = hand_err.clone(); h.sort_by(|a, b| a.partial_cmp(b).unwrap()); pct(&h, 0.5) },
        0.5 * (ymax - ymin),
        stats_json(&fz),
        mg,
        t_over_n,
        l1_over_n,
        infeasible.iter().map(|(k, v)| format!("{k:?}: {v}")).collect::<Vec<_>>().join(", "),
        vec_json(&q),
    )
    .unwrap();
    s
}

fn main() {
    let mut ticks = 2000usize;
    let mut warmup = 1000usize;
    let mut forms = vec![Formulation::Reduced, Formulation::Full];
    let mut record_path: Option<std::path::PathBuf> = None;
    let mut bench: &StandReach = &TALOS;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let val = args.get(i + 1).cloned().unwrap_or_default();
        match args[i].as_str() {
            "--ticks" => ticks = val.parse().expect("--ticks N"),
            "--warmup" => warmup = val.parse().expect("--warmup N"),
            "--form" => {
                forms = match val.as_str() {
                    "all" => vec![Formulation::Reduced, Formulation::Full],
                    f => vec![f.parse::<Formulation>().expect("--form reduced|full|all")],
                }
            }
            "--record" => record_path = Some(std::path::PathBuf::from(val)),
            "--robot" => {
                bench = match val.as_str() {
                    "talos" => &TALOS,
                    "romeo" => &ROMEO,
                    r => panic!("--robot {r}: talos or romeo"),
                }
            }
            a => panic!("unknown argument {a} (--ticks N --warmup N --form reduced|full|all --record SEQ.bin --robot talos|romeo)"),
        }
        i += 2;
    }
    assert!(ticks > 0, "--ticks must be > 0");
    let erd = osid_benches::erd_dir().expect("example-robot-data not found: set OSID_ERD_DIR to its robots/ directory");
    let urdf = erd.join(bench.urdf);
    let m = bench.model(&erd).unwrap_or_else(|| panic!("{} does not load", urdf.display()));
    let q0 = (bench.initial_q)(&m);
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d, &q0).unwrap();
    let com0 = osid_rbd::center_of_mass(&m, &mut d, &q0, None, None).unwrap();
    let hand0 = osid_rbd::frame_placement(&m, &d, m.frame_id(bench.hand).unwrap());
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let names = m.actuated_joint_names();
    let joints: Vec<String> = names.iter().map(|n| format!("{:?}", n)).collect();
    let qj: Vec<f64> = names.iter().map(|n| q0[m.idx_q[m.joint_id(n).unwrap()]]).collect();
    let lower: Vec<f64> = names.iter().map(|n| m.lower_position_limit[m.idx_q[m.joint_id(n).unwrap()]]).collect();
    let upper: Vec<f64> = names.iter().map(|n| m.upper_position_limit[m.idx_q[m.joint_id(n).unwrap()]]).collect();
    let rot: Vec<f64> = (0..3).flat_map(|r| (0..3).map(move |c| (r, c))).map(|(r, c)| hand0.rotation[(r, c)]).collect();
    let mut out = String::new();
    write!(
        out,
        "{{\"urdf\": {:?}, \"load_before\": {:?}, \"dt\": 0.001, \"warmup\": {warmup}, \"ticks\": {ticks}, \"nq\": {}, \"nv\": {}, \"mass\": {:.12}, \"joint_names\": [{}], \"q0_base\": {}, \"q0_joints\": {}, \"position_limits\": {{\"lower\": {}, \"upper\": {}}}, \"com0\": {}, \"robot\": {:?}, \"armature\": {}, \"feet\": [{}], \"corners\": [{}], \"mu\": {}, \"hand_frame\": {:?}, \"hand0_translation\": {}, \"hand0_rotation_rowmajor\": {}, \"formulations\": {{",
        urdf.display().to_string(),
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" "),
        m.nq,
        m.nv,
        m.total_mass(),
        joints.join(", "),
        vec_json(&q0[..7]),
        vec_json(&qj),
        vec_json(&lower),
        vec_json(&upper),
        vec_json(com0.as_slice()),
        bench.robot,
        bench.armature,
        bench.feet.iter().map(|(n, f)| format!("[{n:?}, {f:?}]")).collect::<Vec<_>>().join(", "),
        bench.corners.iter().map(|c| vec_json(c)).collect::<Vec<_>>().join(", "),
        bench.mu,
        bench.hand,
        vec_json(hand0.translation.as_slice()),
        vec_json(&rot),
    )
    .unwrap();
    for (k, form) in forms.iter().enumerate() {
        let tag = form.to_string();
        let mut seq = Vec::new();
        let rec = if k == 0 && record_path.is_some() { Some(&mut seq) } else { None };
        let r = run(bench, &m, &q0, *form, warmup, ticks, hand0.translation.y, rec);
        if let (0, Some(p)) = (k, &record_path) {
            std::fs::write(p, &seq).unwrap_or_else(|e| panic!("--record {}: {e}", p.display()));
        }
        if k > 0 {
            out.push_str(", ");
        }
        write!(out, "{tag:?}: {r}").unwrap();
    }
    out.push_str("}}");
    println!("{out}");
}
