//! Fusion off the control thread (§4.4.3): a worker thread owns the volume; the control loop
//! hands it camera poses (from the robot's kinematics, at camera rate) and later takes the height
//! map the worker published after fusing that frame.
//!
//! Per request the worker renders the depth image the camera sees from the pose, applies the
//! stereo noise (its own seeded generator: the frames' noise is the same run after run), fuses
//! it, samples the corridor height map over the grid's ground rectangle and sends it back. Maps
//! circulate: the control side swaps the published map with its own and returns the old one for
//! the worker to refill, so neither [`FusionWorker::request`] nor [`FusionWorker::join`]
//! allocates (bounded channels, preallocated buffers).
//!
//! Determinism in simulation: the control side joins the map of a frame requested at tick `t`
//! at a fixed later tick `t + L` ([`FusionWorker::join`] blocks only if the worker is slower
//! than `L`), so what the landing reads depends on the sim time, not on thread scheduling.
use crate::corridor::CorridorSetup;
use crate::error::{Result, VisionError};
use crate::surface::{HeightMap, Rect, SurfaceMap};
use crate::tsdf::Tsdf;
use osid_rbd::SE3;
use rand::SeedableRng;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

/// Requests the worker queues at most (the control side keeps at most one in flight).
pub const QUEUE: usize = 4;

/// The worker thread and its channels.
pub struct FusionWorker {
    requests: Option<SyncSender<SE3>>,
    published: Receiver<Result<HeightMap>>,
    recycle: SyncSender<HeightMap>,
    handle: Option<JoinHandle<()>>,
    in_flight: usize,
    /// Frames fused so far.
    pub frames: usize,
}

impl FusionWorker {
    /// Starts the worker on `setup`'s camera, noise and grid (the volume is allocated here, so a
    /// grid above the memory cap is an error of this call); maps sample the grid's ground
    /// rectangle every voxel. `noise_seed` seeds the frames' noise.
    pub fn spawn(setup: CorridorSetup, noise_seed: u64) -> Result<(FusionWorker, HeightMap)> {
        let tsdf = Tsdf::new(setup.grid, setup.tsdf)?;
        let rect = ground_rect(&setup);
        let voxel = setup.grid.voxel;
        let empty = || HeightMap::sample(&NoMap, &rect, voxel);
        let (req_tx, req_rx) = sync_channel::<SE3>(QUEUE);
        let (pub_tx, pub_rx) = sync_channel::<Result<HeightMap>>(QUEUE);
        let (rec_tx, rec_rx) = sync_channel::<HeightMap>(QUEUE + 2);
        for _ in 0..2 {
            let _ = rec_tx.try_send(empty());
        }
        let handle = std::thread::Builder::new()
            .name("osid-vision".into())
            .spawn(move || worker(setup, tsdf, rect, noise_seed, (req_rx, pub_tx, rec_rx)))
            .map_err(|e| VisionError::Worker(format!("cannot spawn: {e}")))?;
        let worker = FusionWorker { requests: Some(req_tx), published: pub_rx, recycle: rec_tx, handle: Some(handle), in_flight: 0, frames: 0 };
        Ok((worker, empty()))
    }

    /// Asks for the frame seen from camera pose `pose` (returns at once); more than [`QUEUE`]
    /// frames not joined yet is an error.
    pub fn request(&mut self, pose: &SE3) -> Result<()> {
        let tx = self.requests.as_ref().ok_or_else(|| VisionError::Worker("stopped".into()))?;
        if self.in_flight >= QUEUE {
            return Err(VisionError::Worker(format!("more than {QUEUE} frames requested and not joined")));
        }
        match tx.try_send(*pose) {
            Ok(()) => {
                self.in_flight += 1;
                Ok(())
            }
            Err(TrySendError::Full(_)) => Err(VisionError::Worker(format!("more than {QUEUE} frames requested and not joined"))),
            Err(TrySendError::Disconnected(_)) => Err(VisionError::Worker("the worker thread ended".into())),
        }
    }

    /// Frames requested and not joined yet.
    pub fn in_flight(&self) -> usize {
        self.in_flight
    }

    /// Waits for the map published after the oldest requested frame and swaps it into `map`
    /// (the previous map goes back to the worker). Nothing requested: returns at once.
    pub fn join(&mut self, map: &mut HeightMap) -> Result<()> {
        if self.in_flight == 0 {
            return Ok(());
        }
        let mut fresh = self.published.recv().map_err(|_| VisionError::Worker("the worker thread ended".into()))??;
        self.in_flight -= 1;
        self.frames += 1;
        std::mem::swap(map, &mut fresh);
        let _ = self.recycle.try_send(fresh);
        Ok(())
    }
}

impl Drop for FusionWorker {
    /// Closes the requests and waits for the worker to finish the frame it is on (its
    /// publishing never blocks: at most [`QUEUE`] frames are unjoined).
    fn drop(&mut self) {
        self.requests.take();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The grid's ground rectangle (its x-y extent, samples at every voxel from its corner).
fn ground_rect(setup: &CorridorSetup) -> Rect {
    let g = &setup.grid;
    Rect { x: [g.origin.x, g.origin.x + g.voxel * g.dims[0] as f64], y: [g.origin.y, g.origin.y + g.voxel * g.dims[1] as f64] }
}

/// Nothing known: the map before the first frame.
struct NoMap;
impl SurfaceMap for NoMap {
    fn height(&self, _: f64, _: f64) -> Option<f64> {
        None
    }
}

type Channels = (Receiver<SE3>, SyncSender<Result<HeightMap>>, Receiver<HeightMap>);

/// The worker's loop: per pose, render, noise, fuse, resample into a recycled map, publish.
fn worker(setup: CorridorSetup, mut tsdf: Tsdf, rect: Rect, noise_seed: u64, (requests, published, recycled): Channels) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(noise_seed);
    while let Ok(pose) = requests.recv() {
        let fused = setup.depth_image(&pose, &mut rng).and_then(|image| tsdf.fuse(&image, &setup.intrinsics, &pose));
        let out = fused.map(|_| {
            let mut map = recycled.try_recv().unwrap_or_else(|_| HeightMap::sample(&NoMap, &rect, setup.grid.voxel));
            map.resample(&tsdf);
            map
        });
        if published.send(out).is_err() {
            return;
        }
    }
}
