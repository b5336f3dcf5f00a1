//! Top-down pictures of a navmesh, drawn with `modnav_core::draw`.

use crate::Navigator;
use glam::Vec3;
use modnav_core::{draw, Rgb8, TriangleSoup};

/// Island colours (cycled).
const ISLAND: [[u8; 3]; 8] = [
    [60, 140, 220],
    [230, 120, 40],
    [60, 170, 80],
    [200, 60, 160],
    [220, 190, 40],
    [120, 90, 200],
    [40, 180, 180],
    [170, 80, 60],
];

/// The xz origin and extent (cells) of a navigator's picture.
fn frame(nav: &Navigator) -> ((f32, f32), f32, f32) {
    if let Some(nm) = nav.cells() {
        let cs = nm.settings.cell_size;
        return (nm.origin, nm.nx as f32 * cs, nm.nz as f32 * cs);
    }
    let pm = nav.polys().expect("one of the two fidelities");
    let (lo, hi): (Vec3, Vec3) = pm.bounds;
    ((lo.x, lo.z), hi.x - lo.x, hi.z - lo.z)
}

/// A top-down picture (x to the right, z down, `px_per_m` pixels per metre): islands in distinct
/// colours (physical: cells; habitat: polygons) over `geometry` (triangle centres in grey, when
/// given), a 1 m scale bar bottom-left.
pub fn top_down(nav: &Navigator, geometry: Option<&TriangleSoup>, px_per_m: f32) -> Rgb8 {
    let (origin, wx, wz) = frame(nav);
    let (w, h) = ((wx * px_per_m).ceil() as u32 + 1, (wz * px_per_m).ceil() as u32 + 24);
    let mut img = Rgb8::filled(w.max(64), h.max(64), [255, 255, 255]);
    let to_px = |x: f32, z: f32| pixel_of(nav, px_per_m, x, z);
    if let Some(g) = geometry {
        for t in &g.triangles {
            let c = (g.positions[t[0] as usize] + g.positions[t[1] as usize] + g.positions[t[2] as usize]) / 3.0;
            let (px, pz) = to_px(c.x, c.z);
            draw::put(&mut img, px, pz, [150, 150, 150]);
        }
    }
    let all = f32::NEG_INFINITY..=f32::INFINITY;
    for_each_pixel(nav, origin, px_per_m, all, |px, pz, island| {
        draw::put(&mut img, px, pz, ISLAND[island as usize % ISLAND.len()]);
    });
    let by = img.height as i64 - 10;
    draw::scale_bar(&mut img, 8, by, px_per_m as i64, [0, 0, 0]);
    img
}

/// The world point `(x, z)` as a pixel of [`top_down`]`(nav, _, px_per_m)`.
pub fn pixel_of(nav: &Navigator, px_per_m: f32, x: f32, z: f32) -> (i64, i64) {
    let (o, _, _) = frame(nav);
    (((x - o.0) * px_per_m) as i64, ((z - o.1) * px_per_m) as i64)
}

/// Calls `f(px, pz, island)` for every pixel (of a picture with its origin at world `origin` =
/// `(x, z)` and `px_per_m` pixels per metre) covered by navigable surface whose height lies in
/// `heights`: physical cells as squares, habitat polygons by their pixel centres.
pub fn for_each_pixel(
    nav: &Navigator,
    origin: (f32, f32),
    px_per_m: f32,
    heights: std::ops::RangeInclusive<f32>,
    mut f: impl FnMut(i64, i64, u32),
) {
    let to_px = |x: f32, z: f32| (((x - origin.0) * px_per_m) as i64, ((z - origin.1) * px_per_m) as i64);
    if let Some(nm) = nav.cells() {
        let cs = nm.settings.cell_size;
        let span = (cs * px_per_m).ceil().max(1.0) as i64;
        for (i, n) in nm.nodes.iter().enumerate().filter(|(_, n)| heights.contains(&n.y)) {
            let (x0, z0) = to_px(nm.origin.0 + n.x as f32 * cs, nm.origin.1 + n.z as f32 * cs);
            for pz in z0..z0 + span {
                for px in x0..x0 + span {
                    f(px, pz, nm.island[i]);
                }
            }
        }
    }
    if let Some(pm) = nav.polys() {
        // Each pixel centre inside an enabled polygon.
        let on_floor = |p: &crate::habitat::mesh::Poly| heights.contains(&p.min.y) || heights.contains(&p.max.y);
        for (i, p) in pm.polys.iter().enumerate().filter(|(_, p)| p.enabled && on_floor(p)) {
            let v = pm.poly_verts(i as u32);
            let (x0, z0) = to_px(p.min.x, p.min.z);
            let (x1, z1) = to_px(p.max.x, p.max.z);
            for pz in z0..=z1 {
                for px in x0..=x1 {
                    let q = Vec3::new(
                        origin.0 + (px as f32 + 0.5) / px_per_m,
                        0.0,
                        origin.1 + (pz as f32 + 0.5) / px_per_m,
                    );
                    if crate::habitat::mesh::point_in_polygon(q, &v) {
                        f(px, pz, p.island);
                    }
                }
            }
        }
    }
}
