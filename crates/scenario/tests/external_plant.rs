//! A session driven from outside: the test steps a native simulator itself, pushes its state and
//! sensed contacts into the session's external plant each tick and applies the torques the
//! session returns. The run must be the native session's, tick for tick and bit for bit (state,
//! torques, solver iterations), with the same checks at the end.
mod common;
use common::root;
use osid_scenario::{build, ExternalPlant, Scenario, SensedContact, Session, SessionOptions};
use osid_sim::{SimOptions, Simulator};

/// Per tick: the state the controller saw, its torques and its active-set iterations.
type Tick = (Vec<f64>, Vec<f64>, Vec<f64>, usize);

fn options(backend: &str) -> SessionOptions {
    SessionOptions { backend: Some(backend.into()), ..Default::default() }
}

fn record(s: &Session) -> Tick {
    (s.q().to_vec(), s.v().to_vec(), s.controller().output().tau.as_slice().to_vec(), s.controller().output().iterations)
}

fn native_run(sc: Scenario) -> (Vec<Tick>, osid_scenario::RunSummary) {
    let mut s = Session::new(sc, options("native")).unwrap();
    let mut ticks = vec![];
    while s.step().unwrap() {
        ticks.push(record(&s));
    }
    (ticks, s.finish().unwrap())
}

fn push(s: &mut Session, sim: &Simulator) {
    let plant: &mut ExternalPlant = s.external().expect("an external plant");
    plant.push_state(sim.time(), sim.q(), sim.v()).unwrap();
    plant.push_contacts(sim.contacts().iter().map(|c| SensedContact { joint: c.joint, point: c.point, normal: c.normal, force: c.force, gap: c.gap }));
}

fn external_run(sc: Scenario) -> (Vec<Tick>, osid_scenario::RunSummary) {
    let model = build::load_model(&sc).unwrap();
    let scene = build::load_scene(&sc).unwrap();
    let q0 = build::initial_q(&sc, &model).unwrap();
    let opts = SimOptions { dt: *sc.spec.dt.get_ref(), substeps: sc.spec.sim.substeps.max(1), ..Default::default() };
    let mut sim = Simulator::new(model.clone(), &scene, opts).unwrap();
    sim.set_state(&q0, &vec![0.0; model.nv]).unwrap();
    let mut s = Session::new(sc, options("external")).unwrap();
    let mut ticks = vec![];
    loop {
        push(&mut s, &sim);
        if !s.step().unwrap() {
            break;
        }
        ticks.push(record(&s));
        let tau = s.external().unwrap().tau().to_vec();
        sim.step(&tau).unwrap();
    }
    (ticks, s.finish().unwrap())
}

#[test]
fn external_native_plant_reproduces_the_native_run() {
    let sc = Scenario::from_file(root().join("scenarios/reach.toml")).unwrap();
    let (native, ns) = native_run(sc.clone());
    let (external, es) = external_run(sc);
    assert!(native.len() > 2000, "{} ticks", native.len());
    assert_eq!(native.len(), external.len());
    for (k, (a, b)) in native.iter().zip(&external).enumerate() {
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.0), bits(&b.0), "q differs at tick {k}");
        assert_eq!(bits(&a.1), bits(&b.1), "v differs at tick {k}");
        assert_eq!(bits(&a.2), bits(&b.2), "τ differs at tick {k}");
        assert_eq!(a.3, b.3, "iterations differ at tick {k}");
    }
    assert_eq!(ns.steps_fired, es.steps_fired);
    assert_eq!(ns.checks, es.checks);
    assert_eq!(ns.max_unplanned_force.to_bits(), es.max_unplanned_force.to_bits());
    assert_eq!(ns.final_contact_fz, es.final_contact_fz);
}

#[test]
fn external_plant_rejects_a_state_of_the_wrong_size() {
    let sc = Scenario::from_file(root().join("scenarios/reach.toml")).unwrap();
    let mut s = Session::new(sc, options("external")).unwrap();
    let e = s.external().unwrap().push_state(0.0, &[0.0; 3], &[0.0; 2]).unwrap_err();
    assert!(e.to_string().contains("external plant: state of size"), "{e}");
}
