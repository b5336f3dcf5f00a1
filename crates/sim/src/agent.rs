//! The agent: body size, sensor mount, action space and step sizes (habitat-lab's ObjectNav
//! benchmark values by default).

use glam::{Quat, Vec3};
use modnav_core::{InputError, Intrinsics, Pose};
use serde::{Deserialize, Serialize};

/// Habitat's discrete ObjectNav actions, with habitat-lab's ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// End the episode (id 0).
    Stop,
    /// Translate forward by `forward_step` (id 1).
    MoveForward,
    /// Rotate counter-clockwise (seen from above) by `turn_angle` (id 2).
    TurnLeft,
    /// Rotate clockwise by `turn_angle` (id 3).
    TurnRight,
    /// Tilt the sensors up by `tilt_angle` (id 4).
    LookUp,
    /// Tilt the sensors down by `tilt_angle` (id 5).
    LookDown,
}

impl Action {
    /// All actions in id order.
    pub const ALL: [Action; 6] =
        [Action::Stop, Action::MoveForward, Action::TurnLeft, Action::TurnRight, Action::LookUp, Action::LookDown];

    /// habitat-lab's action id.
    pub fn id(self) -> u8 {
        Action::ALL.iter().position(|a| *a == self).unwrap_or(0) as u8
    }

    /// The action with habitat-lab's id `id` (0–5).
    pub fn from_id(id: u64) -> Option<Action> {
        usize::try_from(id).ok().and_then(|i| Action::ALL.get(i).copied())
    }

    /// The action with habitat-lab's name `name` (`stop`, `move_forward`, …; exact).
    pub fn from_name(name: &str) -> Option<Action> {
        Action::ALL.iter().copied().find(|a| a.name() == name)
    }

    /// habitat-lab's action name.
    pub fn name(self) -> &'static str {
        match self {
            Action::Stop => "stop",
            Action::MoveForward => "move_forward",
            Action::TurnLeft => "turn_left",
            Action::TurnRight => "turn_right",
            Action::LookUp => "look_up",
            Action::LookDown => "look_down",
        }
    }
}

/// Agent body, sensors and action sizes. Defaults are habitat-lab's ObjectNav HM3D/HSSD benchmark
/// values (`objectnav_hm3d.yaml`, `task/objectnav.yaml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AgentConfig {
    /// Body height, metres (navmesh `agent_height`).
    pub height: f32,
    /// Body radius, metres (navmesh `agent_radius`).
    pub radius: f32,
    /// Sensor mount height above the base, metres (`[0, h, 0]`).
    pub sensor_height: f32,
    /// Initial sensor tilt, degrees (positive looks up).
    pub initial_tilt_deg: f32,
    /// `move_forward` distance, metres.
    pub forward_step: f32,
    /// `turn_left`/`turn_right` angle, degrees.
    pub turn_angle_deg: f32,
    /// `look_up`/`look_down` angle, degrees.
    pub tilt_angle_deg: f32,
    /// Slide along walls on collision (habitat's default); ObjectNav turns it off.
    pub allow_sliding: bool,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub image_height: u32,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f32,
    /// Depth sensor minimum, metres (habitat clips depth to [min, max]).
    pub min_depth: f32,
    /// Depth sensor maximum, metres.
    pub max_depth: f32,
}

impl Default for AgentConfig {
    fn default() -> Self {
        Self {
            height: 0.88,
            radius: 0.18,
            sensor_height: 0.88,
            initial_tilt_deg: 0.0,
            forward_step: 0.25,
            turn_angle_deg: 30.0,
            tilt_angle_deg: 30.0,
            allow_sliding: false,
            width: 640,
            image_height: 480,
            hfov_deg: 79.0,
            min_depth: 0.5,
            max_depth: 5.0,
        }
    }
}

impl AgentConfig {
    /// The camera intrinsics of the sensors.
    pub fn intrinsics(&self) -> Result<Intrinsics, InputError> {
        Intrinsics::from_hfov_deg(self.width, self.image_height, self.hfov_deg)
    }

    /// Checks every field, naming the bad one.
    pub fn validate(&self) -> Result<(), InputError> {
        let pos = [
            ("agent.height", self.height),
            ("agent.radius", self.radius),
            ("agent.forward_step", self.forward_step),
            ("agent.turn_angle_deg", self.turn_angle_deg),
            ("agent.max_depth", self.max_depth),
        ];
        for (field, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(InputError::new("", field, "a positive number").found(v));
            }
        }
        if !(self.min_depth >= 0.0 && self.min_depth < self.max_depth) {
            return Err(InputError::new("", "agent.min_depth", "0 ≤ min_depth < max_depth").found(self.min_depth));
        }
        self.intrinsics().map(|_| ())
    }
}

/// Where the agent is: base position on the floor, body rotation about +Y, and sensor tilt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AgentState {
    /// Base position (on the navmesh), metres.
    pub position: Vec3,
    /// Body rotation (yaw only for a navigating agent).
    pub rotation: Quat,
    /// Sensor tilt about the body's local +X, radians (positive looks up).
    pub tilt: f32,
}

impl AgentState {
    /// The body pose.
    pub fn body(&self) -> Pose {
        Pose::new(self.position, self.rotation)
    }

    /// The camera pose for a sensor mounted `sensor_height` above the base.
    pub fn camera(&self, sensor_height: f32) -> Pose {
        Pose::new(
            self.position + self.rotation * Vec3::new(0.0, sensor_height, 0.0),
            (self.rotation * Quat::from_rotation_x(self.tilt)).normalize(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_match_habitat_lab() {
        assert_eq!(Action::Stop.id(), 0);
        assert_eq!(Action::MoveForward.id(), 1);
        assert_eq!(Action::TurnLeft.id(), 2);
        assert_eq!(Action::TurnRight.id(), 3);
        assert_eq!(Action::LookDown.name(), "look_down");
    }

    #[test]
    fn camera_sits_on_the_mount_and_tilts_up() {
        let s = AgentState { position: Vec3::new(1.0, 0.0, 2.0), rotation: Quat::IDENTITY, tilt: 30f32.to_radians() };
        let cam = s.camera(0.88);
        assert!((cam.position - Vec3::new(1.0, 0.88, 2.0)).length() < 1e-6);
        let f = cam.forward();
        assert!((f.y - 0.5).abs() < 1e-6 && (f.z + 30f32.to_radians().cos()).abs() < 1e-6);
    }

    #[test]
    fn bad_config_names_the_field() {
        let c = AgentConfig { radius: -1.0, ..Default::default() };
        assert!(c.validate().unwrap_err().to_string().contains("agent.radius"));
    }
}
