//! The ObjectNav simulator: an agent with Habitat's action space and collision rule, its sensors,
//! the episode runtime, habitat-lab's measures and habitat-sim's greedy PointGoal controller.
//!
//! * [`agent`] — [`AgentConfig`] (ObjectNav defaults), [`Action`], [`AgentState`].
//! * [`simulator`] — [`Simulator`]: reset, step (move/turn/look, `try_step` without sliding by
//!   default), observations with GPS+compass ([`Observation`]).
//! * [`metrics`] — DistanceToGoal, Success, SPL, SoftSPL exactly as habitat-lab's `nav.py`
//!   ([`Measures`]), and the static SR@k metrics ([`static_metrics`]).
//! * [`follower`] — habitat-sim's `GreedyGeodesicFollower` over the true navmesh (oracle) or an
//!   occupancy grid the caller gives ([`GridSpace`]).
//! * [`task`] — an ObjectNav episode in progress: the simulator, its measures and termination.

pub mod agent;
pub mod follower;
pub mod metrics;
pub mod simulator;
pub mod task;

pub use agent::{Action, AgentConfig, AgentState};
pub use follower::{GreedyFollower, GridSpace, NavSpace, PlanSpace};
pub use metrics::{static_metrics, DistanceTo, Measures, MetricConfig, StaticMetrics};
pub use simulator::{Observation, SensorBackend, Simulator};
pub use task::{EpisodeSpec, ObjectNavTask, StepOutcome};

/// Why the simulator could not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Bad input, naming where it came from.
    #[error(transparent)]
    Input(#[from] modnav_core::InputError),
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] modnav_render::RenderError),
    /// The navmesh could not be built.
    #[error(transparent)]
    Nav(#[from] modnav_nav::NavError),
}
