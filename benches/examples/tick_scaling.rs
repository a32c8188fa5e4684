//! How the controller's tick grows with the robot's size (nv) and with the number of contacts.
//!
//! Every robot runs the same kind of stack as the TALOS stand-and-reach comparison
//! (`osid_benches::stacks::talos_stand_reach`): planar contacts on its feet, then joint position
//! limits, joint velocity limits, CoM (kp 30), one hand's SE3 following a 1 Hz, 5 cm sinusoid
//! (kp 50), posture on all joints (kp 10); closed loop by kinematic integration at 1 kHz, the
//! per-tick time `Timings::total_us` (rigid-body terms + formulation + HQP solve) measured after a
//! warm-up.
//!
//! * **Size**: hrp2c (nv 36), TALOS (`talos_reduced`, nv 38) and Romeo (nv 61) from
//!   example-robot-data, and generated trees: a free-floating base with two legs and two arms of
//!   `k` revolute joints each (nv = 6 + 4k, from 26 to 62; with fewer than 5 arm joints the
//!   hand's SE3 task cannot be met), standing on both feet.
//! * **Contact points**: a generated tree with eight legs of three joints ending in point feet
//!   (the first under the base's centre, so that every set of feet holds the CoM; three joints
//!   leave the base free under each point contact) and two arms of six joints (nv 42), with 1 to
//!   8 of its feet in contact.
//!
//! Prints a table, the fitted growth (a power law t ∝ nv^b over the generated trees; a line
//! t = a + b·n over the contacts), and writes `--json FILE` and `--svg FILE` (the figure of
//! `benches/README.md`).
//!
//! ```sh
//! cargo run --release -p osid-benches --example tick_scaling -- [--ticks 1000] [--warmup 300] [--repeat 1] [--form reduced|full] [--json out.json] [--svg out.svg]
//! ```
//! `--repeat N` runs each measurement N times and keeps the run with the lowest median (on a
//! shared machine, the least disturbed).
use nalgebra::Vector3;
use osid_benches::stacks::{self, set_joint};
use osid_capture::figures::{Figure, Item, LegendAt, Mark, Marker, Panel, Style};
use osid_rbd::{Model, SE3, UrdfOptions};
use osid_tasks::{tasks::*, *};
use std::fmt::Write as _;
use std::sync::Arc;

/// A robot of the measurement: its model, the initial configuration, its feet (frame and sole
/// size; `None`: a point foot) and the frame of the hand that the SE3 task moves.
struct Robot {
    name: String,
    model: Arc<Model>,
    q0: Vec<f64>,
    feet: Vec<(String, Option<(f64, f64)>)>,
    hand: String,
}

/// The axis of joint `j` of a limb: a yaw first, then roll and pitch alternating (pitch twice as
/// often), so that every limb of three joints or more spans both tilts.
fn limb_axis(j: usize) -> &'static str {
    match j {
        0 => "0 0 1",
        _ if j % 3 == 1 => "1 0 0",
        _ => "0 1 0",
    }
}

/// One serial limb of `k` revolute joints hanging from `parent` at `origin`, total length `len`
/// and mass `mass`, ending in a fixed frame `{name}_tip`.
fn limb_urdf(out: &mut String, name: &str, parent: &str, origin: [f64; 3], k: usize, len: f64, mass: f64) {
    let (l, m) = (len / k as f64, mass / k as f64);
    let (ixx, izz) = (m * l * l / 12.0 + m * 4e-4, m * 8e-4);
    let mut prev = parent.to_string();
    for j in 0..k {
        let link = format!("{name}_{j}");
        let o = if j == 0 { origin } else { [0.0, 0.0, -l] };
        let _ = write!(
            out,
            r#"<link name="{link}"><inertial><origin xyz="0 0 {c}"/><mass value="{m}"/><inertia ixx="{ixx}" iyy="{ixx}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="{link}_joint" type="revolute"><parent link="{prev}"/><child link="{link}"/><origin xyz="{} {} {}"/><axis xyz="{}"/><limit lower="-2.5" upper="2.5" velocity="10" effort="300"/></joint>
"#,
            o[0],
            o[1],
            o[2],
            limb_axis(j),
            c = -l / 2.0,
        );
        prev = link;
    }
    let _ = write!(out, r#"<link name="{name}_tip"/><joint name="{name}_tip_fixed" type="fixed"><parent link="{prev}"/><child link="{name}_tip"/><origin xyz="0 0 {}"/></joint>
"#, -l);
}

/// A free-floating base (12 kg box) with `legs` legs of `leg_k` joints (0.7 m, 6 kg each) under
/// it ([`hip`]) and `arms` arms of `arm_k` joints (0.5 m, 3 kg each) at its shoulders.
fn tree_urdf(legs: usize, leg_k: usize, arms: usize, arm_k: usize) -> String {
    let mut s = String::from(r#"<robot name="tree"><link name="base"><inertial><mass value="12"/><inertia ixx="0.3" iyy="0.3" izz="0.2" ixy="0" ixz="0" iyz="0"/></inertial></link>
"#);
    for i in 0..legs {
        limb_urdf(&mut s, &format!("leg{i}"), "base", hip(i, legs), leg_k, 0.7, 6.0);
    }
    for i in 0..arms {
        let y = if i % 2 == 0 { -0.2 } else { 0.2 };
        limb_urdf(&mut s, &format!("arm{i}"), "base", [0.0, y, 0.35], arm_k, 0.5, 3.0);
    }
    s.push_str("</robot>");
    s
}

/// Where leg `i` of `legs` hangs from the base: two legs side by side; more legs, the first under
/// the base's centre (so that every set of feet in contact holds the CoM over its polygon) and
/// the others on a circle of 15 cm.
fn hip(i: usize, legs: usize) -> [f64; 3] {
    let (r, a) = match (legs, i) {
        (2, _) => (0.1, std::f64::consts::PI * i as f64 + std::f64::consts::FRAC_PI_2),
        (_, 0) => (0.0, 0.0),
        _ => (0.15, std::f64::consts::TAU * (i - 1) as f64 / (legs - 1) as f64),
    };
    [r * a.cos(), r * a.sin(), -0.1]
}

/// Bends every pitch joint by ±0.25 rad alternately (the legs are off the stretched singularity),
/// and lowers the base so that the lowest foot is on z = 0. `sole`: the feet's planar contact
/// size, `None` for point feet.
fn tree_robot(name: String, (legs, leg_k): (usize, usize), (arms, arm_k): (usize, usize), sole: Option<(f64, f64)>) -> Robot {
    let opts = UrdfOptions { free_flyer: true, ..Default::default() };
    let m = Arc::new(Model::from_urdf_str(&tree_urdf(legs, leg_k, arms, arm_k), &opts).expect("generated tree"));
    let mut q = osid_rbd::neutral(&m);
    let limbs = (0..legs).map(|i| (format!("leg{i}"), leg_k)).chain((0..arms).map(|i| (format!("arm{i}"), arm_k)));
    for (limb, k) in limbs {
        for j in (0..k).filter(|j| limb_axis(*j) == "0 1 0") {
            set_joint(&m, &mut q, &format!("{limb}_{j}_joint"), if j % 2 == 0 { 0.25 } else { -0.25 });
        }
    }
    let feet: Vec<_> = (0..legs).map(|i| (format!("leg{i}_tip"), sole)).collect();
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
    let low = feet.iter().map(|(f, ..)| osid_rbd::frame_placement(&m, &d, m.frame_id(f).unwrap()).translation.z).fold(f64::MAX, f64::min);
    q[2] -= low;
    Robot { name, model: m, q0: q, feet, hand: "arm0_tip".into() }
}

/// The stand-and-reach stack on `robot`, with its first `contacts` feet in contact.
fn stand_reach(r: &Robot, contacts: usize, form: Formulation) -> Controller {
    let m = &r.model;
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
    for (i, (frame, sole)) in r.feet.iter().take(contacts).enumerate() {
        let name = format!("foot{i}");
        let c = match sole {
            Some((lx, ly)) => Contact::rectangle(&name, frame, *lx, *ly),
            None => Contact::point(&name, frame),
        };
        ctrl.add_contact(c.with_friction(Friction::Pyramid { mu: 0.7, generators: 4 }), 0.0, 0.0).unwrap();
    }
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, &r.q0).unwrap();
    let com = osid_rbd::center_of_mass(m, &mut d, &r.q0, None, None).unwrap();
    let h0 = osid_rbd::frame_placement(m, &d, m.frame_id(&r.hand).unwrap());
    ctrl.push_task(Box::new(JointPositionLimits::new("position_limits")), 0).unwrap();
    ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
    ctrl.push_task(Box::new(Com::new("com", com, Gains::critical(30.0))), 2).unwrap();
    let mut se3 = Se3::new("hand", &r.hand, h0, Gains::critical(50.0));
    se3.reference = Reference::Function(Arc::new(move |t: f64| {
        let (w, a) = (std::f64::consts::TAU, stacks::TALOS_AMPLITUDE);
        let mut s = Se3Sample::constant(SE3::new(h0.rotation, h0.translation + Vector3::new(0.0, a * (w * t).sin(), 0.0)));
        s.vel.linear.y = a * w * (w * t).cos();
        s.acc.linear.y = -a * w * w * (w * t).sin();
        s
    }));
    ctrl.push_task(Box::new(se3), 3).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", m, &r.q0[7..], 10.0)), 4).unwrap();
    ctrl
}

/// The three example-robot-data / repository humanoids, standing on both soles.
fn humanoids() -> Vec<Robot> {
    let mut out = Vec::new();
    let hrp2c = stacks::hrp2c_model();
    let q = stacks::hrp2c_initial_q(&hrp2c);
    out.push(Robot { name: "hrp2c".into(), model: hrp2c, q0: q, feet: soles("r_sole", "l_sole", 0.24, 0.136), hand: "r_wrist".into() });
    if let Some(talos) = stacks::talos_model() {
        let q = stacks::talos_initial_q(&talos);
        out.push(Robot { name: "TALOS".into(), model: talos, q0: q, feet: soles("right_sole_link", "left_sole_link", 0.21, 0.124), hand: stacks::TALOS_HAND.into() });
    }
    if let Some(romeo) = osid_benches::erd_dir().and_then(|erd| stacks::ROMEO.model(&erd)) {
        let q = stacks::romeo_initial_q(&romeo);
        out.push(Robot { name: "Romeo".into(), model: romeo, q0: q, feet: soles("r_sole", "l_sole", 0.22, 0.12), hand: stacks::ROMEO.hand.into() });
    }
    out
}

fn soles(r: &str, l: &str, lx: f64, ly: f64) -> Vec<(String, Option<(f64, f64)>)> {
    vec![(r.into(), Some((lx, ly))), (l.into(), Some((lx, ly)))]
}

/// One measurement: median and p90 of the tick (µs), the mean HQP iterations, the variables,
/// and the ticks where a level above the posture was not solved exactly.
struct Sample {
    median: f64,
    p90: f64,
    iterations: f64,
    n_variables: usize,
    not_optimal: usize,
}

fn measure(r: &Robot, contacts: usize, form: Formulation, warmup: usize, ticks: usize) -> Sample {
    let m = &r.model;
    let mut ctrl = stand_reach(r, contacts, form);
    let (mut q, mut v, mut q2, mut dq) = (r.q0.clone(), vec![0.0; m.nv], vec![0.0; m.nq], vec![0.0; m.nv]);
    let (mut total, mut iters, mut n_variables, mut not_optimal) = (Vec::with_capacity(ticks), 0.0, 0, 0);
    for k in 0..warmup + ticks {
        let o = ctrl.solve(&q, &v, k as f64 * 1e-3).expect("solve");
        for i in 0..m.nv {
            v[i] += o.qdd[i] * 1e-3;
            dq[i] = v[i] * 1e-3;
        }
        if k >= warmup {
            total.push(o.timings.total_us);
            iters += o.iterations as f64 / ticks as f64;
            n_variables = o.n_variables;
            let exact = match &o.status {
                Some(SolveStatus::Optimal) => true,
                Some(SolveStatus::Infeasible(levels)) => levels.iter().all(|(_, names, _)| names.iter().all(|n| n == "posture")),
                _ => false,
            };
            not_optimal += usize::from(!exact);
        }
        osid_rbd::integrate(m, &q, &dq, &mut q2).unwrap();
        std::mem::swap(&mut q, &mut q2);
    }
    total.sort_by(f64::total_cmp);
    let at = |p: f64| total[((p * total.len() as f64).ceil() as usize).clamp(1, total.len()) - 1];
    Sample { median: at(0.5), p90: at(0.9), iterations: iters, n_variables, not_optimal }
}

/// Least-squares line y = a + b x.
fn fit_line(pts: &[(f64, f64)]) -> (f64, f64) {
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let sxy: f64 = pts.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = pts.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

struct Row {
    group: &'static str,
    form: Formulation,
    robot: String,
    nv: usize,
    contacts: usize,
    s: Sample,
}

fn main() {
    let (mut ticks, mut warmup, mut form, mut repeat) = (1000usize, 300usize, Formulation::Reduced, 1usize);
    let (mut json, mut svg) = (None::<String>, None::<String>);
    let args: Vec<String> = std::env::args().skip(1).collect();
    for w in args.chunks(2) {
        let val = w.get(1).cloned().unwrap_or_default();
        match w[0].as_str() {
            "--ticks" => ticks = val.parse().expect("--ticks N"),
            "--warmup" => warmup = val.parse().expect("--warmup N"),
            "--repeat" => repeat = val.parse::<usize>().expect("--repeat N").max(1),
            "--form" => form = if val == "full" { Formulation::Full } else { Formulation::Reduced },
            "--json" => json = Some(val),
            "--svg" => svg = Some(val),
            o => panic!("unknown option {o} (--ticks N --warmup N --repeat N --form reduced|full --json F --svg F)"),
        }
    }
    let mut rows = Vec::new();
    let mut run = |group: &'static str, r: &Robot, contacts: usize, form: Formulation| {
        // The least disturbed of `repeat` runs (lowest median): a load burst from elsewhere
        // only ever adds time.
        let s = (0..repeat).map(|_| measure(r, contacts, form, warmup, ticks)).min_by(|a, b| a.median.total_cmp(&b.median)).unwrap();
        eprintln!("{group:9} {form:22} {:8} nv {:2} contacts {contacts}: median {:7.1} µs, p90 {:7.1} µs, {:5.1} iterations, {} variables, {} ticks not exact", r.name, r.model.nv, s.median, s.p90, s.iterations, s.n_variables, s.not_optimal);
        rows.push(Row { group, form, robot: r.name.clone(), nv: r.model.nv, contacts, s });
    };
    for r in humanoids() {
        run("humanoid", &r, 2, form);
    }
    for k in 5..=14 {
        run("tree", &tree_robot(format!("tree k={k}"), (2, k), (2, k), Some((0.10, 0.06))), 2, form);
    }
    let spider = tree_robot("tree 8 legs".into(), (8, 3), (2, 6), None);
    // The reduced formulation needs three non-collinear points; its explicit-force variant
    // takes any contact set (thesis §3.3.3).
    let explicit = Formulation::ReducedExplicitForce;
    for n in 1..=8 {
        run("contacts", &spider, n, explicit);
    }
    if form != explicit {
        for n in (if form == Formulation::Reduced { 3 } else { 1 })..=8 {
            run("contacts", &spider, n, form);
        }
    }
    report(&rows, form, json.as_deref(), svg.as_deref());
}

/// The contact sweep's rows in formulation `form`, and their line fit (µs, µs per point).
fn contact_curve(rows: &[Row], form: Formulation) -> (Vec<&Row>, (f64, f64)) {
    let v: Vec<&Row> = rows.iter().filter(|r| r.group == "contacts" && r.form == form).collect();
    let fit = fit_line(&v.iter().map(|r| (r.contacts as f64, r.s.median)).collect::<Vec<_>>());
    (v, fit)
}

fn report(rows: &[Row], form: Formulation, json: Option<&str>, svg: Option<&str>) {
    let pick = |g: &str| rows.iter().filter(|r| r.group == g).collect::<Vec<_>>();
    let (trees, humans) = (pick("tree"), pick("humanoid"));
    let (_, exponent) = fit_line(&trees.iter().map(|r| ((r.nv as f64).ln(), r.s.median.ln())).collect::<Vec<_>>());
    let mut forms = vec![Formulation::ReducedExplicitForce];
    if form != forms[0] {
        forms.push(form);
    }
    let curves: Vec<_> = forms.iter().map(|f| (*f, contact_curve(rows, *f))).collect();
    println!("| robot | formulation | nv | contacts | variables | median µs | p90 µs | iterations | ticks not exact |\n|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        println!("| {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {} |", r.robot, r.form, r.nv, r.contacts, r.s.n_variables, r.s.median, r.s.p90, r.s.iterations, r.s.not_optimal);
    }
    println!("\n{form} formulation. Generated trees: median tick ∝ nv^{exponent:.2} (least squares on logs, nv {}–{}).", trees[0].nv, trees[trees.len() - 1].nv);
    for (f, (v, (a, b))) in &curves {
        println!("Contact points (nv {}), {f}: median tick ≈ {a:.1} + {b:.1} µs per point (least squares, {}–{} points).", v[0].nv, v[0].contacts, v[v.len() - 1].contacts);
    }
    if let Some(path) = json {
        write_json(path, rows, form, exponent, &curves);
    }
    if let Some(path) = svg {
        write_svg(path, form, exponent, &trees, &humans, &curves);
    }
}

type Curve<'a> = (Formulation, (Vec<&'a Row>, (f64, f64)));

fn write_json(path: &str, rows: &[Row], form: Formulation, exponent: f64, curves: &[Curve]) {
    let items: Vec<String> = rows
        .iter()
        .map(|r| format!("{{\"group\": \"{}\", \"formulation\": \"{}\", \"robot\": \"{}\", \"nv\": {}, \"contacts\": {}, \"variables\": {}, \"median_us\": {:.3}, \"p90_us\": {:.3}, \"iterations\": {:.2}, \"not_exact\": {}}}", r.group, r.form, r.robot, r.nv, r.contacts, r.s.n_variables, r.s.median, r.s.p90, r.s.iterations, r.s.not_optimal))
        .collect();
    let fits: Vec<String> = curves.iter().map(|(f, (_, (a, b)))| format!("\"{f}\": {{\"base_us\": {a:.3}, \"per_point_us\": {b:.3}}}")).collect();
    let text = format!("{{\"formulation\": \"{form}\", \"nv_exponent\": {exponent:.4}, \"contact_fits\": {{{}}}, \"rows\": [\n{}\n]}}\n", fits.join(", "), items.join(",\n"));
    std::fs::write(path, text).expect("--json: cannot write");
}

fn write_svg(path: &str, form: Formulation, exponent: f64, trees: &[&Row], humans: &[&Row], curves: &[Curve]) {
    let pts = |v: &[&Row], x: fn(&Row) -> f64| v.iter().map(|r| (x(r), r.s.median)).collect::<Vec<_>>();
    let colors = [(31, 119, 180), (44, 160, 44)];
    let (blue, orange) = (Style::line(colors[0], 2.0), Style::line((255, 127, 14), 2.0));
    let mut size = Panel { title: Some(format!("{form}: tick against nv (∝ nv^{exponent:.2})")), x_label: "nv".into(), y_label: "median tick (µs)".into(), legend: LegendAt::UpperLeft, ..Default::default() };
    size.items.push(Item::new(Mark::Line(pts(trees, |r| r.nv as f64)), blue, "generated trees (2 legs, 2 arms)"));
    size.items.push(Item::plain(Mark::Points(pts(trees, |r| r.nv as f64), Marker::Circle), blue));
    size.items.push(Item::new(Mark::Points(pts(humans, |r| r.nv as f64), Marker::Square), orange, "hrp2c, TALOS, Romeo"));
    for r in humans {
        size.items.push(Item::plain(Mark::Text(r.nv as f64, r.s.median, format!(" {}", r.robot)), orange));
    }
    let nv = curves[0].1.0[0].nv;
    let mut cont = Panel { title: Some(format!("tick against contact points (nv {nv})")), x_label: "point contacts".into(), y_label: "median tick (µs)".into(), legend: LegendAt::UpperLeft, ..Default::default() };
    for (k, (f, (v, (_, b)))) in curves.iter().enumerate() {
        let st = Style::line(colors[k % 2], 2.0);
        cont.items.push(Item::new(Mark::Line(pts(v, |r| r.contacts as f64)), st, format!("{f} ({b:+.1} µs per point)")));
        cont.items.push(Item::plain(Mark::Points(pts(v, |r| r.contacts as f64), Marker::Circle), st));
    }
    let top = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(0.0, f64::max) * 1.1;
    size.y_range = Some((0.0, top(&pts(trees, |r| r.nv as f64)).max(top(&pts(humans, |r| r.nv as f64)))));
    cont.y_range = Some((0.0, curves.iter().map(|(_, (v, _))| top(&pts(v, |r| r.contacts as f64))).fold(0.0, f64::max)));
    let fig = Figure { title: "osid controller tick".into(), panels: vec![size, cont], size: (1200, 500) };
    fig.write_svg(std::path::Path::new(path)).expect("--svg: cannot write");
}
