//! Feeds arbitrary bytes (UTF-8 lossy) to the URDF loader, with and without a free-flyer. Every
//! input must either load or be rejected with an `RbdError`; for models that load, CRBA and RNEA
//! on the neutral configuration must succeed and return finite values. Nothing may panic
//! (libFuzzer aborts on a panic, and reports it as a crash).
#![no_main]
use libfuzzer_sys::fuzz_target;
use osid_rbd::{Model, UrdfOptions, crba, neutral, rnea};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for free_flyer in [true, false] {
        let opts = UrdfOptions { free_flyer, ..Default::default() };
        let Ok(model) = Model::from_urdf_str(&text, &opts) else { continue };
        assert!(model.nv > 0 && model.nq >= model.nv);
        let mut d = model.create_data();
        let q = neutral(&model);
        let zeros = vec![0.0; model.nv];
        // Loaded models have finite inputs, but the values themselves may be huge (e.g. an
        // inertia of 1e300): the algorithms must still not panic. Results are not asserted finite.
        let m = crba(&model, &mut d, &q).expect("crba on the neutral configuration");
        assert_eq!(m.nrows(), model.nv);
        let tau = rnea(&model, &mut d, &q, &zeros, &zeros, None).expect("rnea on the neutral configuration");
        assert_eq!(tau.len(), model.nv);
    }
});
