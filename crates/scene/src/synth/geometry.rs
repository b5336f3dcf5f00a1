//! Mesh building blocks for the generator: tessellated boxes, oriented boxes, cylinders, spheres.

use glam::{Mat4, Vec2, Vec3};

/// An indexed triangle list being built (positions, unit normals, UVs in metres).
#[derive(Debug, Clone, Default)]
pub struct MeshBuilder {
    /// Positions.
    pub positions: Vec<Vec3>,
    /// Unit normals.
    pub normals: Vec<Vec3>,
    /// UVs (1 unit = 1 m of surface, so textures tile per metre).
    pub uvs: Vec<Vec2>,
    /// Triangle indices, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl MeshBuilder {
    /// Number of triangles so far.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Adds a planar quad `origin + s·u + t·v` (s, t ∈ [0,1]) split into `k×k` cells; its normal is `u × v`.
    pub fn quad(&mut self, origin: Vec3, u: Vec3, v: Vec3, k: u32) {
        let k = k.max(1);
        let n = u.cross(v).normalize();
        let base = self.positions.len() as u32;
        let (lu, lv) = (u.length(), v.length());
        for j in 0..=k {
            for i in 0..=k {
                let (s, t) = (i as f32 / k as f32, j as f32 / k as f32);
                self.positions.push(origin + u * s + v * t);
                self.normals.push(n);
                self.uvs.push(Vec2::new(s * lu, t * lv));
            }
        }
        let row = k + 1;
        for j in 0..k {
            for i in 0..k {
                let a = base + j * row + i;
                self.indices.extend_from_slice(&[a, a + 1, a + row + 1, a, a + row + 1, a + row]);
            }
        }
    }

    /// Adds an axis-aligned box from `min` to `max`, each face split into `k×k` cells.
    pub fn aabox(&mut self, min: Vec3, max: Vec3, k: u32) {
        self.oriented_box(Mat4::IDENTITY, min, max, k);
    }

    /// Adds the box `[min, max]` transformed by `m` (a rigid transform).
    pub fn oriented_box(&mut self, m: Mat4, min: Vec3, max: Vec3, k: u32) {
        let d = max - min;
        let (x, y, z) = (Vec3::X * d.x, Vec3::Y * d.y, Vec3::Z * d.z);
        let faces = [
            (min, z, y),     // -X
            (min + x, y, z), // +X
            (min, x, z),     // -Y
            (min + y, z, x), // +Y
            (min, y, x),     // -Z
            (min + z, x, y), // +Z
        ];
        for (o, u, v) in faces {
            let start = self.positions.len();
            self.quad(o, u, v, k);
            if m != Mat4::IDENTITY {
                let r = glam::Mat3::from_mat4(m);
                for p in &mut self.positions[start..] {
                    *p = m.transform_point3(*p);
                }
                for n in &mut self.normals[start..] {
                    *n = (r * *n).normalize();
                }
            }
        }
    }

    /// Adds a closed vertical cylinder (or cone frustum) standing on `base`.
    pub fn cylinder(&mut self, base: Vec3, r_bottom: f32, r_top: f32, height: f32, segments: u32) {
        let s = segments.max(3);
        let b0 = self.positions.len() as u32;
        let slope = (r_bottom - r_top) / height.max(1e-6);
        for i in 0..=s {
            let a = i as f32 / s as f32 * std::f32::consts::TAU;
            let (sin, cos) = a.sin_cos();
            let dir = Vec3::new(cos, 0.0, -sin);
            let n = (dir + Vec3::Y * slope).normalize();
            for (r, y, t) in [(r_bottom, 0.0, 0.0), (r_top, height, 1.0)] {
                self.positions.push(base + dir * r + Vec3::Y * y);
                self.normals.push(n);
                self.uvs.push(Vec2::new(i as f32 / s as f32 * std::f32::consts::TAU * r_bottom.max(r_top), t * height));
            }
        }
        for i in 0..s {
            let a = b0 + i * 2;
            self.indices.extend_from_slice(&[a, a + 2, a + 3, a, a + 3, a + 1]);
        }
        for (y, r, up) in [(0.0, r_bottom, false), (height, r_top, true)] {
            if r <= 0.0 {
                continue;
            }
            let c = self.positions.len() as u32;
            let n = if up { Vec3::Y } else { Vec3::NEG_Y };
            self.positions.push(base + Vec3::Y * y);
            self.normals.push(n);
            self.uvs.push(Vec2::ZERO);
            for i in 0..=s {
                let a = i as f32 / s as f32 * std::f32::consts::TAU;
                let (sin, cos) = a.sin_cos();
                self.positions.push(base + Vec3::new(cos * r, y, -sin * r));
                self.normals.push(n);
                self.uvs.push(Vec2::new(cos * r, sin * r));
            }
            for i in 0..s {
                let (p, q) = (c + 1 + i, c + 2 + i);
                if up {
                    self.indices.extend_from_slice(&[c, p, q])
                } else {
                    self.indices.extend_from_slice(&[c, q, p])
                }
            }
        }
    }

    /// Adds a UV sphere (or ellipsoid with `radii`) centred at `c`.
    pub fn sphere(&mut self, c: Vec3, radii: Vec3, rings: u32, segments: u32) {
        let b0 = self.positions.len() as u32;
        let (rings, segments) = (rings.max(3), segments.max(3));
        for j in 0..=rings {
            let phi = j as f32 / rings as f32 * std::f32::consts::PI;
            for i in 0..=segments {
                let th = i as f32 / segments as f32 * std::f32::consts::TAU;
                let unit = Vec3::new(phi.sin() * th.cos(), phi.cos(), -phi.sin() * th.sin());
                self.positions.push(c + unit * radii);
                self.normals.push((unit / radii).normalize());
                self.uvs.push(Vec2::new(i as f32 / segments as f32, j as f32 / rings as f32));
            }
        }
        let row = segments + 1;
        for j in 0..rings {
            for i in 0..segments {
                let a = b0 + j * row + i;
                self.indices.extend_from_slice(&[a, a + row, a + row + 1, a, a + row + 1, a + 1]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_faces_point_outwards() {
        let mut m = MeshBuilder::default();
        m.aabox(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0), 2);
        assert_eq!(m.triangle_count(), 6 * 2 * 4);
        let c = Vec3::new(0.5, 1.0, 1.5);
        for t in m.indices.chunks(3) {
            let [a, b, d] = [0, 1, 2].map(|i| m.positions[t[i] as usize]);
            let n = (b - a).cross(d - a);
            assert!(n.dot((a + b + d) / 3.0 - c) > 0.0, "inward face");
        }
    }

    #[test]
    fn cylinder_and_sphere_are_outward() {
        let mut m = MeshBuilder::default();
        m.cylinder(Vec3::ZERO, 0.5, 0.3, 1.0, 12);
        m.sphere(Vec3::new(0.0, 0.5, 0.0), Vec3::splat(0.2), 6, 8);
        for t in m.indices.chunks(3) {
            let [a, b, d] = [0, 1, 2].map(|i| m.positions[t[i] as usize]);
            let n = (b - a).cross(d - a);
            if n.length() < 1e-9 {
                continue;
            }
            let axis = Vec3::new(0.0, (a.y + b.y + d.y) / 3.0, 0.0);
            let mid = (a + b + d) / 3.0;
            let out = if (mid - axis).length() < 1e-4 { Vec3::Y * (mid.y - 0.5).signum() } else { mid - axis };
            assert!(n.dot(out) > -1e-6);
        }
    }
}
