//! Triangle soups: what the navmesh is built from and what exporters write.

use glam::Vec3;

/// Triangles as a vertex list and index triples (counter-clockwise seen from the front).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriangleSoup {
    /// Vertex positions (world frame, metres).
    pub positions: Vec<Vec3>,
    /// Vertex indices, three per triangle.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleSoup {
    /// Appends `positions`/`triangles` (indices relative to `positions`).
    pub fn extend(&mut self, positions: &[Vec3], triangles: &[[u32; 3]]) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(positions);
        self.triangles.extend(triangles.iter().map(|t| t.map(|i| i + base)));
    }

    /// Appends the quad `corner, corner+u, corner+u+v, corner+v` as two triangles.
    pub fn quad(&mut self, corner: Vec3, u: Vec3, v: Vec3) {
        let b = self.positions.len() as u32;
        self.positions.extend_from_slice(&[corner, corner + u, corner + u + v, corner + v]);
        self.triangles.extend_from_slice(&[[b, b + 1, b + 2], [b, b + 2, b + 3]]);
    }

    /// Whether there is no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Wavefront OBJ text (`o name`, `v` lines, 1-based `f` lines).
    pub fn to_obj(&self, name: &str) -> String {
        let mut s = format!("# modnav {name}\no {name}\n");
        for p in &self.positions {
            s.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
        }
        for t in &self.triangles {
            s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_and_extends_reindex_and_obj_is_one_based() {
        let mut s = TriangleSoup::default();
        s.quad(Vec3::ZERO, Vec3::Z, Vec3::X);
        s.extend(&[Vec3::ONE, Vec3::Y, Vec3::X], &[[0, 1, 2]]);
        assert_eq!(s.triangles, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6]]);
        let obj = s.to_obj("t");
        assert!(obj.contains("o t\n") && obj.ends_with("f 5 6 7\n"));
        assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), 7);
    }
}
