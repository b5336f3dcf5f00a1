//! Navmesh settings with habitat-sim's names and defaults (`esp::nav::NavMeshSettings`), readable
//! from habitat-sim's NavMeshSettings JSON (camelCase keys; snake_case accepted too).

use modnav_core::InputError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which rules build and query the navmesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fidelity {
    /// habitat-sim's: Recast's voxel rules (heights in whole cells, clearance, climb and radius
    /// rounded to cells, chamfer erosion, watershed regions, small regions dropped) and Detour's
    /// queries (nearest polygon, corridor + string pulling, `tryStep`). The evaluation default:
    /// SR/SPL/DTG as habitat-sim reports them.
    #[default]
    Habitat,
    /// modnav's exact rules: float heights, clearance and erosion measured exactly, any-angle
    /// shortest paths; no path touches geometry (docs/navigation.md says when to use which).
    Physical,
}

impl Fidelity {
    /// `habitat` or `physical`.
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Habitat => "habitat",
            Fidelity::Physical => "physical",
        }
    }
}

impl std::str::FromStr for Fidelity {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "habitat" => Ok(Fidelity::Habitat),
            "physical" => Ok(Fidelity::Physical),
            o => Err(format!("unknown fidelity `{o}` (expected habitat or physical)")),
        }
    }
}

/// Habitat's NavMeshSettings, plus the [`Fidelity`] of the rules applied to them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NavSettings {
    /// Which rules build and query the navmesh (not a habitat-sim setting; `habitat` follows them).
    #[serde(default)]
    pub fidelity: Fidelity,
    /// XZ cell size (m).
    pub cell_size: f32,
    /// Y cell size (m): heights are whole cells in `habitat` fidelity; `physical` keeps float heights.
    pub cell_height: f32,
    /// Agent height (m): the clearance a navigable cell needs.
    pub agent_height: f32,
    /// Agent radius (m): the navigable surface is eroded by it.
    pub agent_radius: f32,
    /// Largest step the agent climbs (m).
    pub agent_max_climb: f32,
    /// Steepest walkable slope (degrees).
    pub agent_max_slope: f32,
    /// Connected pieces with fewer than `region_min_size²` cells are dropped.
    pub region_min_size: f32,
    /// Recast's region merge size (`habitat`; `physical` does not partition regions).
    pub region_merge_size: f32,
    /// Recast polygonisation parameter (`habitat` fidelity).
    pub edge_max_len: f32,
    /// Recast polygonisation parameter (`habitat` fidelity).
    pub edge_max_error: f32,
    /// Recast polygonisation parameter (`habitat` fidelity).
    pub verts_per_poly: f32,
    /// Recast detail-mesh parameter (`habitat` fidelity).
    pub detail_sample_dist: f32,
    /// Recast detail-mesh parameter (`habitat` fidelity).
    pub detail_sample_max_error: f32,
    /// Non-walkable spans within `agent_max_climb` above a walkable one become walkable (curbs).
    pub filter_low_hanging_obstacles: bool,
    /// Spans next to a drop deeper than `agent_max_climb` are not walkable.
    pub filter_ledge_spans: bool,
    /// Spans with less than `agent_height` clearance are not walkable.
    pub filter_walkable_low_height_spans: bool,
    /// Include STATIC objects' geometry (habitat-lab's HSSD ObjectNav config sets this).
    pub include_static_objects: bool,
}

impl Default for NavSettings {
    /// habitat-sim's `NavMeshSettings::setDefaults`.
    fn default() -> Self {
        Self {
            fidelity: Fidelity::Habitat,
            cell_size: 0.05,
            cell_height: 0.2,
            agent_height: 1.5,
            agent_radius: 0.1,
            agent_max_climb: 0.2,
            agent_max_slope: 45.0,
            region_min_size: 20.0,
            region_merge_size: 20.0,
            edge_max_len: 12.0,
            edge_max_error: 1.3,
            verts_per_poly: 6.0,
            detail_sample_dist: 6.0,
            detail_sample_max_error: 1.0,
            filter_low_hanging_obstacles: true,
            filter_ledge_spans: true,
            filter_walkable_low_height_spans: true,
            include_static_objects: false,
        }
    }
}

impl NavSettings {
    /// habitat-lab's ObjectNav agent (HM3D/HSSD): radius 0.18 m, height 0.88 m, static objects included.
    pub fn objectnav() -> Self {
        Self { agent_radius: 0.18, agent_height: 0.88, include_static_objects: true, ..Self::default() }
    }

    /// Reads habitat-sim's NavMeshSettings JSON; missing keys keep their defaults.
    pub fn from_json(bytes: &[u8], file: &Path) -> Result<Self, InputError> {
        let v: serde_json::Value = serde_json::from_slice(bytes)
            .map_err(|e| InputError::new(file, "(root)", "NavMeshSettings JSON").found(e))?;
        let obj = v.as_object().ok_or_else(|| InputError::new(file, "(root)", "a JSON object"))?;
        let mut s = Self::default();
        let num = |camel: &str, snake: &str| -> Result<Option<f32>, InputError> {
            match obj.get(camel).or_else(|| obj.get(snake)) {
                None => Ok(None),
                Some(x) => x
                    .as_f64()
                    .map(|f| Some(f as f32))
                    .filter(|f| f.is_some_and(|f| f.is_finite()))
                    .ok_or_else(|| InputError::new(file, camel, "a finite number").found(x)),
            }
        };
        let flag = |camel: &str, snake: &str| -> Result<Option<bool>, InputError> {
            match obj.get(camel).or_else(|| obj.get(snake)) {
                None => Ok(None),
                Some(x) => x.as_bool().map(Some).ok_or_else(|| InputError::new(file, camel, "true or false").found(x)),
            }
        };
        macro_rules! set {
            ($field:ident, $camel:literal, $snake:literal, $get:ident) => {
                if let Some(x) = $get($camel, $snake)? {
                    s.$field = x;
                }
            };
        }
        set!(cell_size, "cellSize", "cell_size", num);
        set!(cell_height, "cellHeight", "cell_height", num);
        set!(agent_height, "agentHeight", "agent_height", num);
        set!(agent_radius, "agentRadius", "agent_radius", num);
        set!(agent_max_climb, "agentMaxClimb", "agent_max_climb", num);
        set!(agent_max_slope, "agentMaxSlope", "agent_max_slope", num);
        set!(region_min_size, "regionMinSize", "region_min_size", num);
        set!(region_merge_size, "regionMergeSize", "region_merge_size", num);
        set!(edge_max_len, "edgeMaxLen", "edge_max_len", num);
        set!(edge_max_error, "edgeMaxError", "edge_max_error", num);
        set!(verts_per_poly, "vertsPerPoly", "verts_per_poly", num);
        set!(detail_sample_dist, "detailSampleDist", "detail_sample_dist", num);
        set!(detail_sample_max_error, "detailSampleMaxError", "detail_sample_max_error", num);
        set!(filter_low_hanging_obstacles, "filterLowHangingObstacles", "filter_low_hanging_obstacles", flag);
        set!(filter_ledge_spans, "filterLedgeSpans", "filter_ledge_spans", flag);
        set!(
            filter_walkable_low_height_spans,
            "filterWalkableLowHeightSpans",
            "filter_walkable_low_height_spans",
            flag
        );
        set!(include_static_objects, "includeStaticObjects", "include_static_objects", flag);
        s.validate().map_err(|e| e.in_file(file))?;
        Ok(s)
    }

    /// Checks every value is in range.
    pub fn validate(&self) -> Result<(), InputError> {
        let pos =
            [("cell_size", self.cell_size), ("agent_height", self.agent_height), ("cell_height", self.cell_height)];
        for (n, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(InputError::new("", n, "a positive number").found(v));
            }
        }
        for (n, v) in [
            ("agent_radius", self.agent_radius),
            ("agent_max_climb", self.agent_max_climb),
            ("region_min_size", self.region_min_size),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(InputError::new("", n, "a non-negative number").found(v));
            }
        }
        if !(self.agent_max_slope.is_finite() && (0.0..90.0).contains(&self.agent_max_slope)) {
            return Err(InputError::new("", "agent_max_slope", "degrees in [0, 90)").found(self.agent_max_slope));
        }
        Ok(())
    }

    /// A stable hash of the settings (for navmesh caches).
    pub fn hash(&self) -> u64 {
        let s = serde_json::to_string(self).expect("settings serialise");
        modnav_core::fnv1a(s.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn habitat_fixture_json_reads_every_field() {
        let p = modnav_testkit::fixture("habitat-sim/test_navmeshsettings.json");
        let s = NavSettings::from_json(&std::fs::read(&p).unwrap(), &p).unwrap();
        assert_eq!((s.cell_size, s.cell_height, s.agent_height, s.agent_radius), (0.0123, 0.234, 1.2345, 0.123));
        assert_eq!(
            (s.agent_max_climb, s.agent_max_slope, s.region_min_size, s.region_merge_size),
            (0.234, 34.0, 23.0, 25.0)
        );
        assert_eq!((s.edge_max_len, s.edge_max_error, s.verts_per_poly), (23.0, 1.345, 9.0));
        assert_eq!((s.detail_sample_dist, s.detail_sample_max_error), (9.0, 2.0));
        assert!(!s.filter_low_hanging_obstacles && !s.filter_ledge_spans && !s.filter_walkable_low_height_spans);
        assert!(!s.include_static_objects);
        let d = NavSettings::default();
        assert_eq!((d.cell_size, d.agent_height, d.agent_radius, d.agent_max_slope), (0.05, 1.5, 0.1, 45.0));
        let e = NavSettings::from_json(br#"{"cellSize": "big"}"#, Path::new("s.json")).unwrap_err();
        assert!(e.to_string().contains("s.json") && e.to_string().contains("cellSize"));
        assert!(NavSettings::from_json(br#"{"agentMaxSlope": 95}"#, Path::new("s.json")).is_err());
        assert_ne!(d.hash(), NavSettings::objectnav().hash());
    }
}
