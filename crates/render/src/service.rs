//! One renderer for many environments: a sensor service that owns one device and renders the
//! poses many workers submit, batched into one submission per round.
//!
//! Each worker holds a [`SensorClient`] and asks for one observation at a time
//! ([`SensorClient::render`] blocks until its frame is back). The service thread waits for the first
//! request of a round, then gathers what the other clients submit within `gather` (or until every
//! live client has a request in), groups the requests by scene, intrinsics and sensor set, and
//! renders each group with [`Renderer::render_batch`] (one submission and one read-back per
//! [`MAX_BATCH`] poses). Frames are bit-identical to a worker's own renderer's (a batch renders
//! exactly what single renders do). Scenes are uploaded once, on their first request, and kept
//! while the service lives.

use crate::{Frame, GpuScene, RenderError, Renderer, Sensors, MAX_BATCH};
use modnav_core::{Intrinsics, Pose};
use modnav_scene::Scene;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// One observation request.
struct Request {
    scene: Arc<Scene>,
    pose: Pose,
    k: Intrinsics,
    sensors: Sensors,
    reply: Sender<Result<Frame, RenderError>>,
}

/// What the service measured: rounds, batches and frames rendered.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ServiceStats {
    /// Submissions (batches) rendered.
    pub batches: usize,
    /// Frames rendered.
    pub frames: usize,
}

impl ServiceStats {
    /// Mean frames per submission.
    pub fn mean_batch(&self) -> f64 {
        self.frames as f64 / self.batches.max(1) as f64
    }
}

/// The service: its thread renders what the clients submit.
pub struct SensorService {
    tx: Option<Sender<Request>>,
    clients: Arc<AtomicUsize>,
    stats: Arc<std::sync::Mutex<ServiceStats>>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// The adapter the service renders on.
    pub adapter: String,
}

/// A worker's handle on a [`SensorService`] (one per worker; dropping it tells the service one
/// client fewer will submit).
pub struct SensorClient {
    tx: Sender<Request>,
    clients: Arc<AtomicUsize>,
}

impl SensorService {
    /// Opens `renderer`'s device in a service thread that gathers requests for up to `gather`
    /// after the first of a round.
    pub fn new(renderer: Renderer, gather: Duration) -> Self {
        let (tx, rx) = channel::<Request>();
        let clients = Arc::new(AtomicUsize::new(0));
        let stats = Arc::new(std::sync::Mutex::new(ServiceStats::default()));
        let adapter = renderer.adapter.clone();
        let (c, s) = (clients.clone(), stats.clone());
        let thread = std::thread::Builder::new()
            .name("modnav-sensors".into())
            .spawn(move || serve(renderer, rx, gather, c, s))
            .expect("the sensor service thread starts");
        Self { tx: Some(tx), clients, stats, thread: Some(thread), adapter }
    }

    /// A client for one worker.
    pub fn client(&self) -> SensorClient {
        self.clients.fetch_add(1, Ordering::SeqCst);
        SensorClient { tx: self.tx.clone().expect("the service is running"), clients: self.clients.clone() }
    }

    /// Batches and frames rendered so far.
    pub fn stats(&self) -> ServiceStats {
        *self.stats.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl Drop for SensorService {
    fn drop(&mut self) {
        // The thread ends when every sender (this one and the clients') is gone: wait for it when
        // no client is left, else let it finish on its own when the last one goes.
        self.tx = None;
        if let Some(t) = self.thread.take() {
            if self.clients.load(Ordering::SeqCst) == 0 {
                let _ = t.join();
            }
        }
    }
}

impl SensorClient {
    /// Renders `sensors` of `scene` from `pose` through the service (blocks until the frame is
    /// back).
    pub fn render(
        &self,
        scene: &Arc<Scene>,
        pose: &Pose,
        k: &Intrinsics,
        sensors: Sensors,
    ) -> Result<Frame, RenderError> {
        let (reply, back) = channel();
        let req = Request { scene: scene.clone(), pose: *pose, k: *k, sensors, reply };
        self.tx.send(req).map_err(|_| RenderError::Device("the sensor service has stopped".into()))?;
        back.recv().map_err(|_| RenderError::Device("the sensor service has stopped".into()))?
    }
}

impl Drop for SensorClient {
    fn drop(&mut self) {
        self.clients.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The service loop: a round = the first request, then whatever the other clients submit within
/// `gather`; each group of the same scene, intrinsics and sensors is one batch.
fn serve(
    mut r: Renderer,
    rx: Receiver<Request>,
    gather: Duration,
    clients: Arc<AtomicUsize>,
    stats: Arc<std::sync::Mutex<ServiceStats>>,
) {
    let mut scenes: Vec<(Arc<Scene>, GpuScene)> = Vec::new();
    while let Ok(first) = rx.recv() {
        let mut round = vec![first];
        let deadline = Instant::now() + gather;
        while round.len() < clients.load(Ordering::SeqCst).clamp(1, MAX_BATCH) {
            let left = deadline.saturating_duration_since(Instant::now());
            match rx.recv_timeout(left) {
                Ok(req) => round.push(req),
                Err(RecvTimeoutError::Timeout) | Err(RecvTimeoutError::Disconnected) => break,
            }
        }
        while !round.is_empty() {
            // The first request's group, in submission order.
            let key = (Arc::as_ptr(&round[0].scene), round[0].k, round[0].sensors);
            let (group, rest): (Vec<Request>, Vec<Request>) =
                round.into_iter().partition(|q| (Arc::as_ptr(&q.scene), q.k, q.sensors) == key);
            round = rest;
            let idx = match scenes.iter().position(|(s, _)| Arc::ptr_eq(s, &group[0].scene)) {
                Some(i) => i,
                None => {
                    let g = r.upload(&group[0].scene);
                    scenes.push((group[0].scene.clone(), g));
                    scenes.len() - 1
                }
            };
            let poses: Vec<Pose> = group.iter().map(|q| q.pose).collect();
            let result = r.render_batch(&scenes[idx].1, &poses, &group[0].k, group[0].sensors);
            {
                let mut s = stats.lock().unwrap_or_else(|p| p.into_inner());
                s.batches += poses.len().div_ceil(MAX_BATCH);
                s.frames += poses.len();
            }
            match result {
                Ok(frames) => {
                    for (q, f) in group.into_iter().zip(frames) {
                        let _ = q.reply.send(Ok(f));
                    }
                }
                Err(e) => {
                    for q in group {
                        let _ = q.reply.send(Err(e.clone()));
                    }
                }
            }
        }
    }
}
