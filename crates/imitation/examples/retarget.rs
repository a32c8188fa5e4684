//! `cargo run --release -p osid-imitation --example retarget -- 05_02 [stride] [replay.mcap]`:
//! retargets a recording of the data folder onto hrp2c, prints the error per body and the time
//! per frame, and writes the MCAP replay (robot and skeleton side by side) when a path is given.
//! The clip is a BVH file's stem (`05_02`), or a `.c3d` path whose markers are named after the
//! calibration's nodes (z up).
use osid_imitation::*;
use osid_mocap::ReadOptions;
use osid_rbd::{Model, UrdfOptions};
use std::sync::Arc;
use std::time::Instant;

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let clip = args.next().unwrap_or_else(|| "05_02".into());
    let stride: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1);
    let repo = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![repo.join("robots")], ..Default::default() };
    let model = Arc::new(Model::from_urdf_file(repo.join("robots/hrp2c/hrp2c.urdf"), &opts)?);
    let file = if clip.ends_with(".c3d") { clip.clone() } else { format!("{clip}.bvh") };
    let rec = osid_mocap::open(&osid_mocap::data_dir().join(file), &ReadOptions::default())?;
    let q0 = standing(&model, "r_sole")?;
    let calib = Calibration::new(rec.as_ref(), &model, hrp2c_cmu_links(), 1, &q0)?;
    let options = RetargetOptions { stride, ..Default::default() };
    let start = Instant::now();
    let r = retarget(rec.as_ref(), &model, &calib, &q0, &options)?;
    let elapsed = start.elapsed().as_secs_f64();
    println!("{clip}: {} frames (stride {stride}), scale {:.3}, {} Gauss-Newton steps", r.q.len(), calib.scale, r.steps);
    println!("{:<14} {:<12} {:>9} {:>9} {:>9} {:>9}", "node", "frame", "pos rms", "pos max", "ang rms", "ang max");
    for b in &r.bodies {
        let a = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
        println!("{:<14} {:<12} {:>9} {:>9} {:>9} {:>9}", b.node, b.frame, a(b.position_rms), a(b.position_max), a(b.angle_rms), a(b.angle_max));
    }
    if let Some(path) = args.next() {
        let stats = write_replay(&path, rec.as_ref(), &model, &calib, &r, nalgebra::Vector3::new(0.0, 1.0, 0.0))?;
        println!("replay: {path} ({} messages, {} bytes)", stats.messages, stats.bytes);
    }
    println!("time per frame: {:.3} ms ({:.1} steps per frame)", 1e3 * elapsed / r.q.len() as f64, r.steps as f64 / r.q.len() as f64);
    Ok(())
}
