//! The simulator: one scene, its navmesh, the agent and its sensors.
//!
//! Movement follows habitat-sim (`default_controls.py`, `simulator.py::step_filter`):
//! `move_forward` translates the base by `forward_step` along the body's −Z, then the end point is
//! filtered by the navmesh's `try_step` (no sliding for ObjectNav); the step *collided* when
//! `|filtered − start|² + 1e-5 < |unfiltered − start|²`. Turns rotate the body about +Y; looks tilt
//! the sensors about the body's +X (no clamp, as habitat-lab). Every action is a step.

use crate::agent::{Action, AgentConfig, AgentState};
use crate::SimError;
use glam::{Quat, Vec3};
use modnav_core::{DepthF32, Intrinsics, Pose, Rgb8, SemanticU32};
use modnav_nav::Navigator;
use modnav_render::{CpuRasterizer, GpuScene, RaycastSensor, Renderer, SensorClient, Sensors};
use modnav_scene::Scene;
use std::sync::Arc;

/// habitat-sim's collision epsilon in `step_filter`.
const COLLISION_EPS: f32 = 1e-5;

/// What renders the observations.
pub enum SensorBackend {
    /// No images (planning-only runs: the oracle, metrics tests).
    None,
    /// The wgpu renderer (RGB, depth, semantic) with the scene uploaded.
    Gpu(Box<Renderer>, Box<GpuScene>),
    /// The parry3d ray caster (depth and semantic only).
    Raycast(Arc<RaycastSensor>),
    /// The CPU rasteriser (depth and semantic only; no driver, fastest on CPUs for big scenes).
    Cpu(Arc<CpuRasterizer>),
    /// A shared [`modnav_render::SensorService`]: one device for many simulators, their poses
    /// rendered in shared batches (wgpu's images, bit for bit).
    Service(Arc<SensorClient>),
}

impl SensorBackend {
    /// The wgpu renderer on the backend `MODNAV_BACKEND` selects, with `scene` uploaded.
    pub fn gpu(scene: &Scene) -> Result<Self, SimError> {
        let r = Renderer::from_env()?;
        let g = r.upload(scene);
        Ok(SensorBackend::Gpu(Box::new(r), Box::new(g)))
    }

    /// A name for reports.
    pub fn name(&self) -> String {
        match self {
            SensorBackend::None => "none".into(),
            SensorBackend::Gpu(r, _) => format!("wgpu: {}", r.adapter),
            SensorBackend::Raycast(_) => "parry3d ray cast".into(),
            SensorBackend::Cpu(_) => "CPU rasteriser".into(),
            SensorBackend::Service(_) => "wgpu, shared sensor service".into(),
        }
    }
}

/// What the agent receives after a reset or a step.
#[derive(Debug, Clone)]
pub struct Observation {
    /// sRGB colour (absent without a GPU backend).
    pub rgb: Option<Rgb8>,
    /// Raw z-depth in metres, 0 where nothing is hit (see [`habitat_depth`] for habitat's clip/normalise).
    pub depth: Option<DepthF32>,
    /// Instance ids (0 = stage or nothing).
    pub semantic: Option<SemanticU32>,
    /// habitat's episodic GPS: `[forward, right]` of the start frame, metres.
    pub gps: [f32; 2],
    /// habitat's episodic compass: heading relative to the start, radians, counter-clockwise.
    pub compass: f32,
    /// The agent state.
    pub state: AgentState,
    /// The camera's world pose.
    pub camera: Pose,
    /// Whether the last action collided.
    pub collided: bool,
}

/// habitat-lab's depth observation: clip to `[min, max]` then, when `normalize`, map to `[0, 1]`.
/// Pixels with no hit (0) become `min`, i.e. 0 after normalisation.
pub fn habitat_depth(depth: &DepthF32, min: f32, max: f32, normalize: bool) -> DepthF32 {
    let mut out = depth.clone();
    for v in out.data.iter_mut() {
        let c = v.clamp(min, max);
        *v = if normalize { (c - min) / (max - min) } else { c };
    }
    out
}

/// One scene, its navmesh, an agent and its sensors.
pub struct Simulator {
    /// The scene.
    pub scene: Arc<Scene>,
    /// Its navmesh and geodesic queries.
    pub nav: Arc<Navigator>,
    /// The agent's configuration.
    pub config: AgentConfig,
    /// What renders the observations.
    pub sensors: SensorBackend,
    /// Which images to produce.
    pub which: Sensors,
    k: Intrinsics,
    state: AgentState,
    start: AgentState,
}

impl Simulator {
    /// A simulator over `scene` and its navmesh `nav`.
    pub fn new(
        scene: Arc<Scene>,
        nav: Arc<Navigator>,
        config: AgentConfig,
        sensors: SensorBackend,
    ) -> Result<Self, SimError> {
        config.validate()?;
        let k = config.intrinsics()?;
        let s =
            AgentState { position: Vec3::ZERO, rotation: Quat::IDENTITY, tilt: config.initial_tilt_deg.to_radians() };
        Ok(Self { scene, nav, config, sensors, which: Sensors::ALL, k, state: s, start: s })
    }

    /// The sensors' intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.k
    }

    /// The agent state.
    pub fn state(&self) -> AgentState {
        self.state
    }

    /// The state at the last reset.
    pub fn start(&self) -> AgentState {
        self.start
    }

    /// Places the agent (no snapping, as habitat-sim's `set_agent_state`) and observes.
    pub fn reset(&mut self, position: Vec3, rotation: Quat) -> Result<Observation, SimError> {
        self.state = AgentState { position, rotation, tilt: self.config.initial_tilt_deg.to_radians() };
        self.start = self.state;
        self.observe(false)
    }

    /// Applies a body or sensor action without rendering; returns whether it collided.
    pub fn act(&mut self, action: Action) -> bool {
        let c = &self.config;
        match action {
            Action::Stop => false,
            Action::MoveForward => {
                let from = self.state.position;
                let to = from + self.state.rotation * Vec3::new(0.0, 0.0, -c.forward_step);
                let filtered = self.nav.try_step(from, to, c.allow_sliding);
                self.state.position = filtered;
                (filtered - from).length_squared() + COLLISION_EPS < (to - from).length_squared()
            }
            Action::TurnLeft | Action::TurnRight => {
                let sign = if action == Action::TurnLeft { 1.0 } else { -1.0 };
                let q = Quat::from_rotation_y(sign * c.turn_angle_deg.to_radians());
                self.state.rotation = (self.state.rotation * q).normalize();
                // habitat-sim runs the step filter on every body action: a turn re-snaps the
                // agent onto the navmesh (its height), and never collides.
                if self.nav.fidelity() == modnav_nav::Fidelity::Habitat {
                    let p = self.state.position;
                    self.state.position = self.nav.try_step(p, p, c.allow_sliding);
                }
                false
            }
            Action::LookUp | Action::LookDown => {
                let sign = if action == Action::LookUp { 1.0 } else { -1.0 };
                self.state.tilt += sign * c.tilt_angle_deg.to_radians();
                false
            }
        }
    }

    /// Applies an action and observes.
    pub fn step(&mut self, action: Action) -> Result<Observation, SimError> {
        let collided = self.act(action);
        self.observe(collided)
    }

    /// GPS `[forward, right]` and compass of the current state relative to the start.
    pub fn gps_compass(&self) -> ([f32; 2], f32) {
        let local = self.start.rotation.inverse() * (self.state.position - self.start.position);
        let rel = self.state.rotation.inverse() * self.start.rotation;
        let h = rel * Vec3::NEG_Z;
        ([-local.z, local.x], h.x.atan2(-h.z))
    }

    /// Renders the current view.
    pub fn observe(&mut self, collided: bool) -> Result<Observation, SimError> {
        let camera = self.state.camera(self.config.sensor_height);
        let which = self.which;
        // Depth + semantic sensors: no RGB, and only what `which` asks for.
        let depth_only =
            |(d, s): (DepthF32, SemanticU32)| (None, which.depth.then_some(d), which.semantic.then_some(s));
        let (rgb, depth, semantic) = match &mut self.sensors {
            SensorBackend::None => (None, None, None),
            SensorBackend::Gpu(r, g) => {
                let f = r.render_sensors(g, &camera, &self.k, which)?;
                (which.rgb.then_some(f.rgb), which.depth.then_some(f.depth), which.semantic.then_some(f.semantic))
            }
            SensorBackend::Service(c) => {
                let f = c.render(&self.scene, &camera, &self.k, which)?;
                (which.rgb.then_some(f.rgb), which.depth.then_some(f.depth), which.semantic.then_some(f.semantic))
            }
            SensorBackend::Raycast(rc) => depth_only(rc.render(&camera, &self.k)),
            SensorBackend::Cpu(cr) => depth_only(cr.render(&camera, &self.k)),
        };
        let (gps, compass) = self.gps_compass();
        Ok(Observation { rgb, depth, semantic, gps, compass, state: self.state, camera, collided })
    }
}
