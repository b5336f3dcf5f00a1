//! A CPU rasteriser for z-depth and instance ids: no graphics driver, and on CPU-only machines
//! the fastest depth sensor for big scenes (Mesa's llvmpipe/lavapipe shade vertices on one
//! thread; this splits the visible triangles over rayon's threads and merges their images).
//!
//! Same conventions as the wgpu renderer: pixel centres at `(i + 0.5, j + 0.5)`, depth is the
//! z-depth in metres (1/z is interpolated linearly in screen space, as the GPU's perspective-correct
//! interpolation of clip w does), triangles are clipped at the near plane and pixels farther than
//! the far plane are dropped, back faces of single-sided materials are culled (front = counter-
//! clockwise seen from outside), 0 depth and id 0 where nothing is drawn. Coverage is watertight:
//! each edge function is evaluated from the edge's endpoints in a canonical order, so the two
//! triangles sharing an edge get exactly opposite values and a pixel centre on the edge is drawn by
//! both (the nearer wins); no pixel falls between them.

use crate::gpu::cull::outside_frustum;
use glam::{Mat4, Vec3};
use modnav_core::{DepthF32, Intrinsics, Pose, SemanticU32};
use modnav_scene::{Owner, Scene};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::Mutex;

/// Triangles per culling chunk (a mesh's triangles in file order, which keeps chunks compact).
const CHUNK: usize = 512;

struct Chunk {
    tris: Range<usize>,
    min: Vec3,
    max: Vec3,
    mesh: usize,
}

struct MeshRange {
    verts: Range<usize>,
    id: u32,
    cull_back: bool,
}

/// A transformed vertex: screen `(x, y)` in pixels, `1/z` and the z-depth `z`; where `z` is
/// nearer than the near plane, `(x, y)` hold the camera-frame x and y instead (for clipping).
#[derive(Clone, Copy, Default)]
struct Sv {
    x: f32,
    y: f32,
    iz: f32,
    z: f32,
}

/// The CPU depth + semantic rasteriser over one scene's triangles.
pub struct CpuRasterizer {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    meshes: Vec<MeshRange>,
    chunks: Vec<Chunk>,
    /// Working buffers, reused across frames.
    scratch: Mutex<Scratch>,
}

/// Per-frame buffers kept across frames.
#[derive(Default)]
struct Scratch {
    sv: Vec<Sv>,
    /// Depth and ids of the second and later shares.
    extra: Vec<(Vec<f32>, Vec<u32>)>,
    /// Per share: its chunks (nearest first) and its tiles' farthest depth.
    shares: Vec<(Vec<usize>, Vec<f32>)>,
    /// Visible chunks as (squared distance of the nearest box point, chunk).
    order: Vec<(u32, usize)>,
}

/// Side of the square pixel tiles whose farthest depth the occlusion test reads.
const TILE: usize = 8;

struct Camera {
    f: f32,
    cx: f32,
    cy: f32,
    near: f32,
    far: f32,
    width: usize,
    height: usize,
}

impl Camera {
    fn project(&self, x: f32, y: f32, z: f32) -> Sv {
        let iz = 1.0 / z;
        Sv { x: self.cx + self.f * x * iz, y: self.cy - self.f * y * iz, iz, z }
    }

    /// Camera-frame x and y of a transformed vertex.
    fn camera_xy(&self, v: &Sv) -> (f32, f32) {
        if v.z >= self.near {
            ((v.x - self.cx) * v.z / self.f, -(v.y - self.cy) * v.z / self.f)
        } else {
            (v.x, v.y)
        }
    }
}

/// Whether a fragment at depth `z` with id `id` replaces the one stored (`cur_z`, `cur_id`): the
/// nearer wins, the smaller id on an exact tie, so the result does not depend on drawing order.
#[inline(always)]
fn nearer(z: f32, id: u32, cur_z: f32, cur_id: u32) -> bool {
    (z < cur_z) | ((z == cur_z) & (id < cur_id))
}

/// The depth and id images one share of the triangles is drawn into.
struct Target<'a> {
    depth: &'a mut [f32],
    ids: &'a mut [u32],
    /// Per `TILE`² tile: the farthest depth drawn so far (∞ while a pixel is empty); never below
    /// the true value (it is only recomputed, and depths only decrease).
    tiles: &'a mut [f32],
}

impl Target<'_> {
    /// The pixel-centre rectangle a chunk's box can cover (x0, y0, x1, y1, inclusive) and its
    /// nearest z-depth, or `None` when a corner is behind the near plane (no bound: draw it).
    fn footprint(cam: &Camera, view: &Mat4, c: &Chunk) -> Option<([i32; 4], f32)> {
        let (mut lo, mut hi, mut zmin) =
            ((f32::INFINITY, f32::INFINITY), (f32::NEG_INFINITY, f32::NEG_INFINITY), f32::INFINITY);
        for k in 0..8 {
            let p = Vec3::new(
                if k & 1 == 0 { c.min.x } else { c.max.x },
                if k & 2 == 0 { c.min.y } else { c.max.y },
                if k & 4 == 0 { c.min.z } else { c.max.z },
            );
            let q = view.transform_point3(p);
            let z = -q.z;
            if z < cam.near || !z.is_finite() {
                return None;
            }
            let s = cam.project(q.x, q.y, z);
            lo = (lo.0.min(s.x), lo.1.min(s.y));
            hi = (hi.0.max(s.x), hi.1.max(s.y));
            zmin = zmin.min(z);
        }
        // Grown by a hundredth of a pixel: a vertex on the box projects within rounding of it.
        let e = 0.01;
        let x0 = ceil_at_least(lo.0 - 0.5 - e, 0);
        let x1 = floor_at_most(hi.0 - 0.5 + e, cam.width as i32 - 1);
        let y0 = ceil_at_least(lo.1 - 0.5 - e, 0);
        let y1 = floor_at_most(hi.1 - 0.5 + e, cam.height as i32 - 1);
        Some(([x0, y0, x1, y1], zmin))
    }

    /// Whether nothing inside the rectangle can be nearer than `zmin`: every tile it touches
    /// already holds only nearer depths (with a margin for rounding in the interpolated depth).
    fn occluded(&self, cam: &Camera, r: [i32; 4], zmin: f32) -> bool {
        // A rectangle covering no pixel centre is hidden.
        let Some((rows, cols)) = tiles_under(r) else { return true };
        let tw = cam.width.div_ceil(TILE);
        let limit = zmin * (1.0 - 1e-4);
        rows.into_iter().all(|ty| cols.clone().all(|tx| self.tiles[ty * tw + tx] < limit))
    }

    /// Recomputes the farthest depth of the tiles the rectangle touches.
    fn update_tiles(&mut self, cam: &Camera, r: [i32; 4]) {
        let Some((rows, cols)) = tiles_under(r) else { return };
        let tw = cam.width.div_ceil(TILE);
        for ty in rows {
            for tx in cols.clone() {
                let (x0, x1) = (tx * TILE, ((tx + 1) * TILE).min(cam.width));
                let mut m = 0f32;
                for y in ty * TILE..((ty + 1) * TILE).min(cam.height) {
                    m = self.depth[y * cam.width + x0..y * cam.width + x1].iter().fold(m, |a, &d| a.max(d));
                }
                self.tiles[ty * tw + tx] = m;
            }
        }
    }

    /// Draws a run of triangles. The cheap tests (in front of the near plane, facing, covering a
    /// pixel centre) run without branches on groups of 8: most triangles of a big scene fail them,
    /// and branching on each would stall on mispredictions.
    fn run(&mut self, cam: &Camera, sv: &[Sv], tris: &[[u32; 3]], id: u32, cull_back: bool) {
        const G: usize = 8;
        let (bottom, right) = (cam.height as i32 - 1, cam.width as i32 - 1);
        for group in tris.chunks(G) {
            let mut v = [[Sv::default(); 3]; G];
            for (j, t) in group.iter().enumerate() {
                v[j] = t.map(|i| sv[i as usize]);
            }
            // Bit 0: draw as it is; bit 1: crosses the near plane, clip first.
            let mut todo = [0u8; G];
            for j in 0..G {
                let [a, b, c] = v[j];
                let front = (a.z >= cam.near) as u8 + (b.z >= cam.near) as u8 + (c.z >= cam.near) as u8;
                let y0 = ceil_at_least(a.y.min(b.y).min(c.y) - 0.5, 0);
                let y1 = floor_at_most(a.y.max(b.y).max(c.y) - 0.5, bottom);
                let x0 = ceil_at_least(a.x.min(b.x).min(c.x) - 0.5, 0);
                let x1 = floor_at_most(a.x.max(b.x).max(c.x) - 0.5, right);
                let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
                let facing = (area < 0.0) | ((area > 0.0) & !cull_back);
                let draw = (front == 3) & facing & (y0 <= y1) & (x0 <= x1);
                todo[j] = draw as u8 | ((((front > 0) & (front < 3)) as u8) << 1);
            }
            for j in 0..group.len() {
                match todo[j] {
                    0 => {}
                    1 => self.triangle(cam, v[j][0], v[j][1], v[j][2], id, cull_back),
                    _ => self.clipped(cam, v[j], id, cull_back),
                }
            }
        }
    }

    /// Draws a screen-space triangle (vertices in front of the near plane).
    fn triangle(&mut self, cam: &Camera, a: Sv, b: Sv, c: Sv, id: u32, cull_back: bool) {
        // Rows first, then the facing, then columns.
        let y0 = ceil_at_least(a.y.min(b.y).min(c.y) - 0.5, 0);
        let y1 = floor_at_most(a.y.max(b.y).max(c.y) - 0.5, cam.height as i32 - 1);
        if y0 > y1 {
            return;
        }
        // Counter-clockwise in the world seen from the front is clockwise on screen (y down).
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        // Edge functions are positive inside a triangle with positive area: swap front faces' b, c.
        let (b, c, area) = if area < 0.0 {
            (c, b, -area)
        } else if area > 0.0 && !cull_back {
            (b, c, area)
        } else {
            return;
        };
        let x0 = ceil_at_least(a.x.min(b.x).min(c.x) - 0.5, 0);
        let x1 = floor_at_most(a.x.max(b.x).max(c.x) - 0.5, cam.width as i32 - 1);
        if x0 > x1 || !area.is_finite() {
            return;
        }
        let inv = 1.0 / area;
        let (e0, e1, e2) = (Edge::new(b, c), Edge::new(c, a), Edge::new(a, b));
        let (x0, x1) = (x0 as usize, x1 as usize);
        for y in y0 as usize..=y1 as usize {
            let py = y as f32 + 0.5;
            let row = y * cam.width;
            let depth = &mut self.depth[row + x0..=row + x1];
            let ids = &mut self.ids[row + x0..=row + x1];
            // Branch-free over the row (the compiler vectorises it): every pixel is written back,
            // with its old value where the triangle does not cover it or is not nearer.
            for (j, (d, s)) in depth.iter_mut().zip(ids.iter_mut()).enumerate() {
                let px = (x0 + j) as f32 + 0.5;
                // Interior: all three ≥ 0 (after the orientation fix above).
                let (w0, w1, w2) = (e0.at(px, py), e1.at(px, py), e2.at(px, py));
                let inside = (w0 >= 0.0) & (w1 >= 0.0) & (w2 >= 0.0);
                let z = 1.0 / ((w0 * a.iz + w1 * b.iz + w2 * c.iz) * inv);
                let take = inside & nearer(z, id, *d, *s) & (z <= cam.far);
                *d = if take { z } else { *d };
                *s = if take { id } else { *s };
            }
        }
    }

    /// Clips a triangle with a vertex behind the near plane, then draws what is left.
    fn clipped(&mut self, cam: &Camera, t: [Sv; 3], id: u32, cull_back: bool) {
        let p = t.map(|v| {
            let (x, y) = cam.camera_xy(&v);
            Vec3::new(x, y, v.z)
        });
        // A triangle clipped by one plane keeps at most 4 vertices.
        let (mut poly, mut n) = ([Sv::default(); 4], 0);
        for i in 0..3 {
            let (s, e) = (p[i], p[(i + 1) % 3]);
            let (si, ei) = (s.z >= cam.near, e.z >= cam.near);
            if si {
                poly[n] = cam.project(s.x, s.y, s.z);
                n += 1;
            }
            if si != ei {
                let q = s + (e - s) * ((cam.near - s.z) / (e.z - s.z));
                poly[n] = cam.project(q.x, q.y, cam.near);
                n += 1;
            }
        }
        for i in 1..n.saturating_sub(1) {
            self.triangle(cam, poly[0], poly[i], poly[i + 1], id, cull_back);
        }
    }
}

/// The tile rows and columns under a pixel rectangle (x0, y0, x1, y1, inclusive); `None` when it is empty.
fn tiles_under(r: [i32; 4]) -> Option<(std::ops::RangeInclusive<usize>, std::ops::RangeInclusive<usize>)> {
    if r[0] > r[2] || r[1] > r[3] {
        return None;
    }
    let t = |v: i32| v as usize / TILE;
    Some((t(r[1])..=t(r[3]), t(r[0])..=t(r[2])))
}

/// The edge function of `p → q`, set up from the endpoints in a canonical order so that the
/// reversed edge evaluates to exactly the negated value.
struct Edge {
    px: f32,
    py: f32,
    dx: f32,
    dy: f32,
    sign: f32,
}

impl Edge {
    #[inline(always)]
    fn new(p: Sv, q: Sv) -> Self {
        let (p, q, sign) = if (p.x, p.y) <= (q.x, q.y) { (p, q, 1.0) } else { (q, p, -1.0) };
        Edge { px: p.x, py: p.y, dx: q.x - p.x, dy: q.y - p.y, sign }
    }

    #[inline(always)]
    fn at(&self, x: f32, y: f32) -> f32 {
        self.sign * (self.dx * (y - self.py) - self.dy * (x - self.px))
    }
}

/// `max(ceil(v), lo)` without a libm call (`lo ≥ 0`; NaN gives `lo`).
#[inline(always)]
fn ceil_at_least(v: f32, lo: i32) -> i32 {
    // f32::max ignores NaN; on v ≥ 0 truncation is floor.
    let v = v.max(lo as f32);
    let i = v as i32;
    i + ((i as f32) < v) as i32
}

/// `min(floor(v), hi)` without a libm call (NaN gives `hi`; −∞ gives an empty range).
#[inline(always)]
fn floor_at_most(v: f32, hi: i32) -> i32 {
    let v = v.min(hi as f32);
    let i = v as i32;
    i - ((i as f32) > v) as i32
}

impl CpuRasterizer {
    /// Collects the scene's triangles (world frame), instance ids and which materials are single-sided.
    pub fn new(scene: &Scene) -> Self {
        let (mut positions, mut triangles, mut meshes, mut chunks) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (mi, (m, owner)) in scene.meshes.iter().zip(&scene.owners).enumerate() {
            let id = match owner {
                Owner::Stage => 0,
                Owner::Object(i) => scene.objects[*i].id,
            };
            let cull_back = !scene.materials.get(m.material).is_some_and(|mat| mat.double_sided);
            let base = positions.len();
            positions.extend_from_slice(&m.positions);
            meshes.push(MeshRange { verts: base..positions.len(), id, cull_back });
            for c in m.triangles.chunks(CHUNK) {
                let first = triangles.len();
                triangles.extend(c.iter().map(|t| t.map(|i| i + base as u32)));
                let b = modnav_scene::Aabb::from_points(c.iter().flat_map(|t| t.map(|i| m.positions[i as usize])));
                chunks.push(Chunk { tris: first..triangles.len(), min: b.min, max: b.max, mesh: mi });
            }
        }
        Self { positions, triangles, meshes, chunks, scratch: Mutex::new(Scratch::default()) }
    }

    /// Triangles it draws from.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Renders z-depth (metres, 0 where nothing is drawn) and instance ids (0 there too).
    pub fn render(&self, pose: &Pose, k: &Intrinsics) -> (DepthF32, SemanticU32) {
        let mut depth = DepthF32 { width: 0, height: 0, data: Vec::new() };
        let mut ids = SemanticU32 { width: 0, height: 0, data: Vec::new() };
        self.render_into(pose, k, &mut depth, &mut ids);
        (depth, ids)
    }

    /// Renders into existing images (resized as needed), reusing their memory and the working buffers.
    pub fn render_into(&self, pose: &Pose, k: &Intrinsics, depth: &mut DepthF32, ids: &mut SemanticU32) {
        let (w, h) = (k.width as usize, k.height as usize);
        (depth.width, depth.height, ids.width, ids.height) = (k.width, k.height, k.width, k.height);
        let cam = Camera {
            f: k.focal(),
            cx: w as f32 * 0.5,
            cy: h as f32 * 0.5,
            near: k.near,
            far: k.far,
            width: w,
            height: h,
        };
        let view = pose.matrix().inverse();
        let proj = glam::camera::rh::proj::directx::perspective(k.vfov(), w as f32 / h as f32, k.near, k.far);
        let vp = proj * view;
        let mut guard = self.scratch.try_lock();
        let mut own = Scratch::default();
        let scratch: &mut Scratch = match guard.as_deref_mut() {
            Ok(v) => v,
            Err(_) => &mut own,
        };
        // Chunks in the frustum, keyed by the squared distance of their box's nearest point; meshes
        // with a visible chunk get their vertices transformed.
        let eye = pose.position;
        let mut mesh_on = vec![false; self.meshes.len()];
        scratch.order.clear();
        for (i, c) in self.chunks.iter().enumerate() {
            if !outside_frustum(&vp, c.min, c.max) {
                mesh_on[c.mesh] = true;
                scratch.order.push(((eye.clamp(c.min, c.max) - eye).length_squared().to_bits(), i));
            }
        }
        scratch.sv.resize(self.positions.len(), Sv::default());
        self.transform(&view, &cam, &mesh_on, &mut scratch.sv);
        // The visible chunks nearest first (by the nearest point of their box), dealt out in turn
        // to one share per thread, so each share draws near occluders before what they hide. Each
        // share draws into its own buffers, skipping chunks whose screen footprint its own tiles
        // already cover with nearer depths (exact: such a chunk cannot win a pixel), and the
        // images are merged pixel by pixel: the nearest fragment wins, the smaller id on a tie, so
        // the result depends neither on the split nor on the thread count.
        scratch.order.sort_unstable();
        let parts = rayon::current_num_threads().clamp(1, scratch.order.len().max(1));
        let tiles = w.div_ceil(TILE) * h.div_ceil(TILE);
        scratch.shares.resize_with(parts, Default::default);
        for (k, (list, t)) in scratch.shares.iter_mut().enumerate() {
            list.clear();
            list.extend(scratch.order.iter().skip(k).step_by(parts).map(|&(_, i)| i));
            t.clear();
            t.resize(tiles, f32::INFINITY);
        }
        scratch.extra.resize_with(parts - 1, Default::default);
        depth.data.clear();
        depth.data.resize(w * h, f32::INFINITY);
        ids.data.clear();
        ids.data.resize(w * h, 0);
        let sv: &[Sv] = &scratch.sv;
        let mut targets: Vec<(&mut [f32], &mut [u32])> = vec![(&mut depth.data[..], &mut ids.data[..])];
        for (d, s) in scratch.extra.iter_mut() {
            d.clear();
            d.resize(w * h, f32::INFINITY);
            s.clear();
            s.resize(w * h, 0);
            targets.push((&mut d[..], &mut s[..]));
        }
        targets.into_par_iter().zip(scratch.shares.par_iter_mut()).for_each(|((d, s), (list, tiles))| {
            let mut target = Target { depth: d, ids: s, tiles };
            for &ci in list.iter() {
                let c = &self.chunks[ci];
                let fp = Target::footprint(&cam, &view, c);
                if let Some((r, zmin)) = fp {
                    if target.occluded(&cam, r, zmin) {
                        continue;
                    }
                }
                let m = &self.meshes[c.mesh];
                target.run(&cam, sv, &self.triangles[c.tris.clone()], m.id, m.cull_back);
                if let Some((r, _)) = fp {
                    target.update_tiles(&cam, r);
                }
            }
        });
        let extra = &scratch.extra;
        depth.data.par_chunks_mut(w * 16).zip(ids.data.par_chunks_mut(w * 16)).enumerate().for_each(|(r, (d, s))| {
            let at = r * w * 16;
            // Share by share over the rows, branch-free (the compiler vectorises it).
            for (ed, es) in extra {
                let (ed, es) = (&ed[at..at + d.len()], &es[at..at + d.len()]);
                for (((z, id), &ez), &eid) in d.iter_mut().zip(s.iter_mut()).zip(ed).zip(es) {
                    let take = nearer(ez, eid, *z, *id);
                    *z = if take { ez } else { *z };
                    *id = if take { eid } else { *id };
                }
            }
            for z in d.iter_mut() {
                *z = if z.is_finite() { *z } else { 0.0 };
            }
        });
    }

    /// Transforms the vertices of the meshes marked on (in parallel over meshes).
    fn transform(&self, view: &Mat4, cam: &Camera, on: &[bool], sv: &mut [Sv]) {
        let mut parts: Vec<(&mut [Sv], &[Vec3])> = Vec::new();
        // The meshes' vertex ranges tile `positions` in order (see `new`).
        let mut rest = sv;
        for (m, &on) in self.meshes.iter().zip(on) {
            let (mine, tail) = rest.split_at_mut(m.verts.len());
            rest = tail;
            if on {
                parts.push((mine, &self.positions[m.verts.clone()]));
            }
        }
        parts.into_par_iter().for_each(|(out, pos)| {
            for (o, p) in out.iter_mut().zip(pos) {
                let c = view.transform_point3(*p);
                let z = -c.z;
                *o = if z >= cam.near { cam.project(c.x, c.y, z) } else { Sv { x: c.x, y: c.y, iz: 0.0, z } };
            }
        });
    }
}
