//! osid-vision per frame (§4.4.3): rendering one noisy 320 × 240 depth image of the rough-walk
//! scene from hrp2c's head camera, and fusing it into the corridor's 220 × 90 × 16 TSDF.
use criterion::{criterion_group, criterion_main, Criterion};
use osid_vision::{CorridorSetup, Tsdf};
use rand::SeedableRng;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let setup = CorridorSetup::hrp2c_rough_walk(&root, Some(1)).unwrap();
    let poses = setup.camera_poses(20).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let images: Vec<_> = poses.iter().map(|p| setup.depth_image(p, &mut rng).unwrap()).collect();
    eprintln!("vision: grid {:?} voxels, {} bytes", setup.grid.dims, setup.grid.bytes());
    let mut g = c.benchmark_group("vision");
    g.bench_function("render_depth_320x240", |b| b.iter(|| black_box(setup.depth_image(black_box(&poses[10]), &mut rng).unwrap())));
    g.bench_function("tsdf_fuse_frame", |b| {
        let mut tsdf = Tsdf::new(setup.grid, setup.tsdf).unwrap();
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % images.len();
            black_box(tsdf.fuse(black_box(&images[k]), &setup.intrinsics, &poses[k]).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
