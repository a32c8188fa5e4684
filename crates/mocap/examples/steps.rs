//! The step detection (4.6) on a recording: each foot's phases and, with `--trace`, the motion
//! amount every 0.05 s.
//!
//!   cargo run --release -p osid-mocap --example steps -- 08_07 [--trace] [--thesis]
//!
//! Each foot is its ankle and its toe; `--thesis` uses the thesis's threshold (0.1) and takes every
//! moving phase for a step.
use osid_mocap::{Bvh, Skeleton, StepDetector, WorldConvention, data_dir};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("08_07", |s| s.as_str());
    let mut b = Bvh::from_file(data_dir().join(format!("{name}.bvh")))?;
    b.skip_frames(1);
    let s = Skeleton::new(b, WorldConvention::cmu())?;
    let feet = [s.trajectory("LeftFoot")?, s.trajectory("RightFoot")?];
    let d = if args.iter().any(|a| a == "--thesis") { StepDetector::thesis() } else { StepDetector::default() };
    let toes = [s.trajectory("LeftToeBase")?, s.trajectory("RightToeBase")?];
    let both: Vec<Vec<&[nalgebra::Vector3<f64>]>> = (0..2).map(|k| vec![feet[k].as_slice(), toes[k].as_slice()]).collect();
    let both: Vec<&[&[nalgebra::Vector3<f64>]]> = both.iter().map(|v| v.as_slice()).collect();
    let phases = d.phases_of_points(&both, s.bvh.frame_time)?;
    for (f, phases) in ["left", "right"].iter().zip(phases) {
        for p in phases {
            println!("{f:5} {} {:6.3}–{:6.3} s at ({:.3}, {:.3}, {:.3})", if p.stepping { "step  " } else { "ground" }, p.start, p.end, p.mean_position.x, p.mean_position.y, p.mean_position.z);
        }
    }
    if args.iter().any(|a| a == "--trace") {
        let dt = s.bvh.frame_time;
        let amount = |p: &[nalgebra::Vector3<f64>]| d.motion_amount(p, dt, &d.plane_floor(p));
        let (l, r, lt, rt) = (amount(&feet[0]), amount(&feet[1]), amount(&toes[0]), amount(&toes[1]));
        let (lf, ltf) = (d.plane_floor(&feet[0]), d.plane_floor(&toes[0]));
        for i in (0..l.len()).step_by(6) {
            println!("t {:5.2}  left ankle {:5.3} toe {:5.3} (above the floor {:5.3} {:5.3})  right ankle {:5.3} toe {:5.3}", s.time(i), l[i], lt[i], feet[0][i].z - lf[i], toes[0][i].z - ltf[i], r[i], rt[i]);
        }
    }
    Ok(())
}
