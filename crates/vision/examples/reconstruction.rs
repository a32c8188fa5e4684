//! Reconstruction error of the rough-walk corridor against the number of fused frames (§4.4.3):
//! hrp2c's head camera along a walking path, five stone layouts, the TSDF fused with uniform
//! (KinectFusion) and inverse-variance (stereo model) weights. Prints the table and writes the
//! figure (SVG, default `crates/vision/reconstruction.svg`), and the surface fused from 20 frames
//! of layout 1 as a Foxglove point cloud (`/vision/surface`) in an MCAP log (default in the
//! temporary directory).
//!
//!   cargo run --release -p osid-vision --example reconstruction [-- out.svg [out.mcap]]
use osid_vision::*;
use plotters::prelude::*;
use std::time::Instant;

const FRAMES: [usize; 6] = [1, 2, 5, 10, 20, 40];
const LAYOUTS: [u64; 5] = [1, 2, 3, 4, 5];
const WEIGHTS: [(i32, &str); 2] = [(0, "uniform"), (4, "inverse variance")];

/// Mean RMS, mean off-edge RMS, worst max and mean coverage over the layouts, per frame count.
type Row = (usize, f64, f64, f64, f64);

fn main() -> Result<()> {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let default_out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reconstruction.svg");
    let out = std::env::args().nth(1).unwrap_or_else(|| default_out.display().to_string());
    let mut setups: Vec<CorridorSetup> = LAYOUTS.iter().map(|&s| CorridorSetup::hrp2c_rough_walk(&root, Some(s))).collect::<Result<_>>()?;
    let g = &setups[0].grid;
    println!(
        "grid {} x {} x {} voxels of {} m, {:.2} MB; camera {} x {} px; {} layouts of rough_walk.toml",
        g.dims[0],
        g.dims[1],
        g.dims[2],
        g.voxel,
        g.bytes() as f64 / 1e6,
        setups[0].intrinsics.width,
        setups[0].intrinsics.height,
        LAYOUTS.len()
    );
    let mut curves = Vec::new();
    for (p, label) in WEIGHTS {
        println!("\n{label} weights (p = {p}):\n frames  coverage  rms [mm]  rms off-edge [mm]  max [mm]");
        for s in &mut setups {
            s.tsdf.depth_weight_exponent = p;
        }
        let rows: Vec<Row> = FRAMES.iter().map(|&n| row(&setups, n)).collect::<Result<_>>()?;
        for (n, cov, rms, off, max) in &rows {
            println!("{n:7}  {cov:8.3}  {:8.2}  {:17.2}  {:8.1}", 1e3 * rms, 1e3 * off, 1e3 * max);
        }
        curves.push((label, rows));
    }
    fusion_time(&setups[0])?;
    let mcap = std::env::args().nth(2).map(std::path::PathBuf::from).unwrap_or_else(|| std::env::temp_dir().join("osid_vision_surface.mcap"));
    surface_log(&setups[0], &mcap).map_err(|e| VisionError::InvalidGrid(format!("log: {e}")))?;
    println!("surface point cloud: {}", mcap.display());
    figure(&out, &curves).map_err(|e| VisionError::InvalidGrid(format!("figure: {e}")))?;
    println!("figure: {out}");
    Ok(())
}

fn row(setups: &[CorridorSetup], n: usize) -> Result<Row> {
    let (mut rms, mut off, mut max, mut cov) = (0.0, 0.0, 0.0f64, 0.0);
    for s in setups {
        let tsdf = s.reconstruct(n, 7)?;
        let e = ErrorStats::measure(&tsdf, &s.rays, &s.corridor, 0.01, s.grid.voxel);
        rms += e.rms;
        off += e.rms_off_edge;
        max = max.max(e.max);
        cov += e.coverage();
    }
    let k = setups.len() as f64;
    Ok((n, cov / k, rms / k, off / k, max))
}

/// Wall time of rendering and of fusing one frame (median of 20; the machine's load shows).
fn fusion_time(s: &CorridorSetup) -> Result<()> {
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
    let mut tsdf = Tsdf::new(s.grid, s.tsdf)?;
    let (mut render, mut fuse) = (Vec::new(), Vec::new());
    for pose in s.camera_poses(20)? {
        let t0 = Instant::now();
        let image = s.depth_image(&pose, &mut rng)?;
        let t1 = Instant::now();
        tsdf.fuse(&image, &s.intrinsics, &pose)?;
        render.push((t1 - t0).as_secs_f64());
        fuse.push(t1.elapsed().as_secs_f64());
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        1e3 * v[v.len() / 2]
    };
    println!("
per frame (median of 20, wall time): render + noise {:.1} ms, fusion {:.1} ms", median(&mut render), median(&mut fuse));
    Ok(())
}

/// The corridor's surface from 20 frames, every centimetre, as one `PointCloud` at t = 0.
fn surface_log(s: &CorridorSetup, path: &std::path::Path) -> std::result::Result<(), Box<dyn std::error::Error>> {
    use osid_capture::foxglove::messages::PointCloud;
    let tsdf = s.reconstruct(20, 7)?;
    let map = HeightMap::sample(&tsdf, &s.corridor, 0.01);
    let mut log = osid_capture::LogWriter::create(path, &osid_capture::LogOptions { overwrite: true, ..Default::default() })?;
    let ch = log.add_encoded_channel::<PointCloud>("/vision/surface")?;
    log.write_encoded(ch, 0.0, &map.point_cloud("world", 0.0))?;
    log.finish()?;
    Ok(())
}

fn figure(out: &str, curves: &[(&str, Vec<Row>)]) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(out, (720, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("rough_walk corridor: height error vs fused frames (5 layouts)", ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d((1f64..40f64).log_scale(), 0f64..8f64)?;
    chart.configure_mesh().x_label_formatter(&|x| format!("{x:.0}")).x_desc("fused frames").y_desc("RMS error [mm]").draw()?;
    let colors = [BLUE, RED];
    for ((label, rows), c) in curves.iter().zip(colors) {
        let all: Vec<(f64, f64)> = rows.iter().map(|r| (r.0 as f64, 1e3 * r.2)).collect();
        let off: Vec<(f64, f64)> = rows.iter().map(|r| (r.0 as f64, 1e3 * r.3)).collect();
        chart.draw_series(LineSeries::new(all.clone(), c.stroke_width(2)))?.label(format!("{label}: all points")).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        chart.draw_series(all.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
        chart.draw_series(DashedLineSeries::new(off.clone(), 6, 4, c.stroke_width(1)))?.label(format!("{label}: off stone edges")).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(1)));
        chart.draw_series(off.iter().map(|&p| Circle::new(p, 2, c.filled())))?;
    }
    chart.configure_series_labels().position(SeriesLabelPosition::UpperRight).background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    root.present()?;
    Ok(())
}
