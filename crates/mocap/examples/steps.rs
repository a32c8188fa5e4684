//! The step detection (4.6) on a recording: each foot's phases and, with `--trace`, the motion
//! amount every 0.05 s.
//!
//!   cargo run --release -p osid-mocap --example steps -- 08_07 [--trace]
use osid_mocap::{Bvh, Skeleton, StepDetector, WorldConvention, data_dir};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("08_07", |s| s.as_str());
    let mut b = Bvh::from_file(data_dir().join(format!("{name}.bvh")))?;
    b.skip_frames(1);
    let s = Skeleton::new(b, WorldConvention::cmu())?;
    let feet = [s.trajectory("LeftFoot")?, s.trajectory("RightFoot")?];
    let d = StepDetector::default();
    let refs: Vec<&[nalgebra::Vector3<f64>]> = feet.iter().map(|f| f.as_slice()).collect();
    for (f, phases) in ["left", "right"].iter().zip(d.phases(&refs, s.bvh.frame_time)?) {
        for p in phases {
            println!("{f:5} {} {:6.3}–{:6.3} s at ({:.3}, {:.3}, {:.3})", if p.stepping { "step  " } else { "ground" }, p.start, p.end, p.mean_position.x, p.mean_position.y, p.mean_position.z);
        }
    }
    if args.iter().any(|a| a == "--trace") {
        let dt = s.bvh.frame_time;
        let (l, r) = (d.motion_amount(&feet[0], dt, &d.rolling_floor(&feet[0], dt)), d.motion_amount(&feet[1], dt, &d.rolling_floor(&feet[1], dt)));
        for i in (0..l.len()).step_by(6) {
            println!("t {:5.2}  left {:5.3} z {:5.3}  right {:5.3} z {:5.3}", s.time(i), l[i], feet[0][i].z, r[i], feet[1][i].z);
        }
    }
    Ok(())
}
