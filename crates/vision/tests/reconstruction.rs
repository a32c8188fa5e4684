//! The rough-walk corridor reconstructed from the head camera along a walking path: the error
//! against the true scene is bounded and falls as frames are fused, on several stone layouts.
mod common;
use osid_vision::*;

const FRAMES: [usize; 4] = [1, 2, 5, 20];

#[test]
fn corridor_error_is_bounded_and_falls_with_frames() {
    for layout in [1, 2, 3] {
        let setup = CorridorSetup::hrp2c_rough_walk(&common::root(), Some(layout)).unwrap();
        let rows: Vec<ErrorStats> = FRAMES
            .iter()
            .map(|&n| {
                let tsdf = setup.reconstruct(n, 7).unwrap();
                ErrorStats::measure(&tsdf, &setup.rays, &setup.corridor, 0.01, setup.grid.voxel)
            })
            .collect();
        for (n, e) in FRAMES.iter().zip(&rows) {
            println!("layout {layout}, {n:2} frames: coverage {:.3}, rms {:.4} max {:.4}, off-edge rms {:.4}", e.coverage(), e.rms, e.max, e.rms_off_edge);
        }
        for w in rows.windows(2) {
            assert!(w[1].rms_off_edge < w[0].rms_off_edge && w[1].rms < w[0].rms, "layout {layout}: {rows:?}");
            assert!(w[1].coverage() >= w[0].coverage());
        }
        let last = rows.last().unwrap();
        // Away from the stones' edges, 2 mm; over everything (edges, and the ground hidden
        // behind stones, which the volume fills at the stone's height), 4.5 mm RMS and 4 cm max.
        assert!(last.coverage() > 0.97 && last.rms_off_edge < 2.5e-3 && last.rms < 4.5e-3 && last.max < 0.04, "layout {layout}: {last:?}");
    }
}
