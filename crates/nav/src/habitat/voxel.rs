//! Recast 1.6.0's voxelisation, the version habitat-sim builds, written out here because the Rust
//! port (`rerecast`) follows a later Recast in these steps (its ledge filter uses `≥` where 1.6
//! uses `>` and treats the floor below a neighbour's first span differently, and its triangle
//! clipping rounds differently in rare slivers). These fill `rerecast`'s heightfield, so the rest
//! of its pipeline (compaction, erosion, regions, contours, polygons, detail) runs on exactly the
//! spans habitat-sim's Recast makes; `tests/habitat_parity.rs` compares them column by column.
//!
//! * [`rasterize`] — `rcRasterizeTriangles`: each triangle clipped row by row and cell by cell
//!   (vertices on a dividing line go to both sides), span bottom `floor(ymin / ch)`, top
//!   `ceil(ymax / ch)` (at least one cell), merged with the column's spans (`addSpan`: touching
//!   spans merge; the area of the merged span is the higher of the two when their tops are within
//!   `flag_merge` cells, else the new one's).
//! * [`filter_low_hanging`], [`filter_ledges`], [`filter_low_height`] — the three span filters.

use glam::Vec3;
use rerecast::{AreaType, Heightfield, Span, SpanKey};

/// The highest span top (Recast's `RC_SPAN_MAX_HEIGHT`, 13 bits).
const SPAN_MAX_HEIGHT: i32 = (1 << 13) - 1;
/// The "no span above" height the filters use.
const MAX_HEIGHT: i32 = 0xffff;

/// A convex polygon of at most 12 vertices (a triangle clipped by two pairs of lines has ≤ 7).
#[derive(Clone, Copy)]
struct Poly {
    v: [Vec3; 12],
    n: usize,
}

impl Poly {
    const EMPTY: Poly = Poly { v: [Vec3::ZERO; 12], n: 0 };

    fn push(&mut self, p: Vec3) {
        // Clipping a triangle by two pairs of parallel lines never exceeds 7 vertices.
        if self.n < self.v.len() {
            self.v[self.n] = p;
            self.n += 1;
        }
    }
}

/// Splits polygon `inp` by the line `axis = offset` into `below` (≤ side) and `above` (> side)
/// as `dividePoly` does (a vertex on the line goes to both).
fn divide(inp: &Poly, offset: f32, axis: usize, below: &mut Poly, above: &mut Poly) {
    below.n = 0;
    above.n = 0;
    let n = inp.n;
    if n == 0 {
        return;
    }
    let mut d = [0.0f32; 12];
    for (di, v) in d.iter_mut().zip(&inp.v[..n]) {
        *di = offset - v[axis];
    }
    let mut b = n - 1;
    for a in 0..n {
        let (da, db) = (d[a], d[b]);
        if (da >= 0.0) != (db >= 0.0) {
            let s = db / (db - da);
            let (va, vb) = (inp.v[a], inp.v[b]);
            let p = Vec3::new(vb.x + (va.x - vb.x) * s, vb.y + (va.y - vb.y) * s, vb.z + (va.z - vb.z) * s);
            below.push(p);
            above.push(p);
            if da > 0.0 {
                below.push(va);
            } else if da < 0.0 {
                above.push(va);
            }
        } else {
            if da >= 0.0 {
                below.push(inp.v[a]);
                if da != 0.0 {
                    b = a;
                    continue;
                }
            }
            above.push(inp.v[a]);
        }
        b = a;
    }
}

/// One span of a [`Band`]: Recast's `rcSpan` with an arena index for `next`.
#[derive(Clone, Copy)]
struct BandSpan {
    min: u16,
    max: u16,
    area: u8,
    next: u32,
}

/// The end of a band's span list.
const NONE: u32 = u32::MAX;

/// The spans of rows `z0..z1` of the heightfield, rasterised on their own (each band sees every
/// triangle in order, so its columns are exactly those of a serial `rcRasterizeTriangles`).
struct Band {
    z0: i32,
    z1: i32,
    width: usize,
    heads: Vec<u32>,
    spans: Vec<BandSpan>,
    free: Vec<u32>,
}

impl Band {
    /// Rows `z0..z1`, starting from the spans `hf` already holds there.
    fn new(hf: &Heightfield, z0: i32, z1: i32) -> Band {
        let width = hf.width as usize;
        let mut band =
            Band { z0, z1, width, heads: vec![NONE; width * (z1 - z0) as usize], spans: Vec::new(), free: Vec::new() };
        for (i, head) in band.heads.iter_mut().enumerate() {
            let mut column = Vec::new();
            let mut k = hf.spans[z0 as usize * width + i];
            while let Some(key) = k {
                let s = &hf.allocated_spans[key];
                column.push(BandSpan { min: s.min, max: s.max, area: s.area.0, next: NONE });
                k = s.next;
            }
            for mut span in column.into_iter().rev() {
                span.next = *head;
                band.spans.push(span);
                *head = band.spans.len() as u32 - 1;
            }
        }
        band
    }

    /// Recast's `addSpan`: `[smin, smax]` of `area` into column `x` of row `z`, merged with the
    /// spans it touches (the merged area is the higher one where the tops are within `flag_merge`).
    fn add_span(&mut self, x: usize, z: i32, smin: u16, smax: u16, area: u8, flag_merge: i32) {
        let col = x + (z - self.z0) as usize * self.width;
        let (mut nmin, mut nmax, mut narea) = (smin, smax, area);
        let mut prev = NONE;
        let mut cur = self.heads[col];
        while cur != NONE {
            let s = self.spans[cur as usize];
            if s.min > nmax {
                break;
            }
            if s.max < nmin {
                prev = cur;
                cur = s.next;
                continue;
            }
            nmin = nmin.min(s.min);
            nmax = nmax.max(s.max);
            if (nmax as i32 - s.max as i32).abs() <= flag_merge {
                narea = narea.max(s.area);
            }
            self.free.push(cur);
            cur = s.next;
            match prev {
                NONE => self.heads[col] = cur,
                p => self.spans[p as usize].next = cur,
            }
        }
        let span = BandSpan { min: nmin, max: nmax, area: narea, next: cur };
        let key = match self.free.pop() {
            Some(k) => {
                self.spans[k as usize] = span;
                k
            }
            None => {
                self.spans.push(span);
                self.spans.len() as u32 - 1
            }
        };
        match prev {
            NONE => self.heads[col] = key,
            p => self.spans[p as usize].next = key,
        }
    }
}

/// `rcRasterizeTriangles` of `triangles` (with their `areas`) into `hf`, adding to the spans it
/// holds. The grid is cut into bands of rows rasterised in parallel; each band clips every
/// triangle exactly as the serial loop does (the row cuts before the band included), so the
/// spans do not depend on the number of threads.
pub fn rasterize(hf: &mut Heightfield, vertices: &[Vec3], triangles: &[[u32; 3]], areas: &[AreaType], flag_merge: i32) {
    use rayon::prelude::*;
    let h = hf.height as i32;
    // Each triangle's rows (`rasterizeTri`'s z0..=z1), `None` where it misses the heightfield.
    let rows: Vec<Option<(i32, i32)>> =
        triangles.par_iter().map(|t| rows_of(hf, t.map(|i| vertices[i as usize]))).collect();
    let bands = (rayon::current_num_threads() * 4).clamp(1, h.max(1) as usize) as i32;
    let bands: Vec<Band> = (0..bands)
        .map(|b| Band::new(hf, b * h / bands, (b + 1) * h / bands))
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|mut band| {
            for (i, r) in rows.iter().enumerate() {
                if let Some((z0, z1)) = *r {
                    if z1 >= band.z0 && z0 < band.z1 {
                        let t = triangles[i].map(|k| vertices[k as usize]);
                        rasterize_rows(hf, &mut band, t, (z0, z1), areas[i].0, flag_merge);
                    }
                }
            }
            band
        })
        .collect();
    hf.allocated_spans.clear();
    for band in &bands {
        for (i, &head) in band.heads.iter().enumerate() {
            let mut column = Vec::new();
            let mut k = head;
            while k != NONE {
                column.push(band.spans[k as usize]);
                k = band.spans[k as usize].next;
            }
            let mut next = None;
            for s in column.into_iter().rev() {
                next = Some(hf.allocated_spans.insert(Span { min: s.min, max: s.max, area: AreaType(s.area), next }));
            }
            hf.spans[band.z0 as usize * band.width + i] = next;
        }
    }
}

/// The rows `rasterizeTri` clips triangle `t` into, `None` where it misses the heightfield.
fn rows_of(hf: &Heightfield, t: [Vec3; 3]) -> Option<(i32, i32)> {
    let (bmin, bmax) = (hf.aabb.min, hf.aabb.max);
    let [v0, v1, v2] = t;
    let (tmin, tmax) = (v0.min(v1).min(v2), v0.max(v1).max(v2));
    if tmin.x > bmax.x || tmax.x < bmin.x || tmin.y > bmax.y || tmax.y < bmin.y || tmin.z > bmax.z || tmax.z < bmin.z {
        return None;
    }
    let (ics, h) = (1.0 / hf.cell_size, hf.height as i32);
    let z0 = (((tmin.z - bmin.z) * ics) as i32).clamp(-1, h - 1);
    let z1 = (((tmax.z - bmin.z) * ics) as i32).clamp(0, h - 1);
    Some((z0, z1))
}

/// `rasterizeTri` of triangle `t` (rows `z0..=z1`, area `area`) restricted to `band`'s rows.
fn rasterize_rows(hf: &Heightfield, band: &mut Band, t: [Vec3; 3], (z0, z1): (i32, i32), area: u8, flag_merge: i32) {
    let (bmin, bmax) = (hf.aabb.min, hf.aabb.max);
    let (cs, ch) = (hf.cell_size, hf.cell_height);
    let (ics, ich) = (1.0 / cs, 1.0 / ch);
    let w = hf.width as i32;
    let by = bmax.y - bmin.y;
    {
        let [v0, v1, v2] = t;
        let (mut p0, mut p1, mut p2, mut p3, mut p4) =
            (Poly::EMPTY, Poly::EMPTY, Poly::EMPTY, Poly::EMPTY, Poly::EMPTY);
        let (mut inp, mut rest, mut row, cell, mut rest_row) = (&mut p0, &mut p1, &mut p2, &mut p3, &mut p4);
        for v in [v0, v1, v2] {
            inp.push(v);
        }
        for z in z0..=z1.min(band.z1 - 1) {
            let cell_z = bmin.z + z as f32 * cs;
            divide(inp, cell_z + cs, 2, row, rest);
            std::mem::swap(&mut inp, &mut rest);
            if row.n < 3 || z < band.z0 {
                continue;
            }
            let (mut min_x, mut max_x) = (row.v[0].x, row.v[0].x);
            for v in &row.v[1..row.n] {
                min_x = min_x.min(v.x);
                max_x = max_x.max(v.x);
            }
            let x0 = ((min_x - bmin.x) * ics) as i32;
            let x1 = ((max_x - bmin.x) * ics) as i32;
            if x1 < 0 || x0 >= w {
                continue;
            }
            let (x0, x1) = (x0.clamp(-1, w - 1), x1.clamp(0, w - 1));
            for x in x0..=x1 {
                let cx = bmin.x + x as f32 * cs;
                divide(row, cx + cs, 0, cell, rest_row);
                std::mem::swap(&mut row, &mut rest_row);
                if cell.n < 3 || x < 0 {
                    continue;
                }
                let cell = &cell.v[..cell.n];
                let (mut smin, mut smax) = (cell[0].y, cell[0].y);
                for v in &cell[1..] {
                    smin = smin.min(v.y);
                    smax = smax.max(v.y);
                }
                smin -= bmin.y;
                smax -= bmin.y;
                if smax < 0.0 || smin > by {
                    continue;
                }
                let (smin, smax) = (smin.max(0.0), smax.min(by));
                let lo = ((smin * ich).floor() as i32).clamp(0, SPAN_MAX_HEIGHT);
                let hi = ((smax * ich).ceil() as i32).clamp(lo + 1, SPAN_MAX_HEIGHT);
                band.add_span(x as usize, z, lo as u16, hi as u16, area, flag_merge);
            }
        }
    }
}

/// The span after `k` in its column, as (key, span).
fn next(hf: &Heightfield, k: Option<SpanKey>) -> Option<(SpanKey, &Span)> {
    k.map(|k| (k, &hf.allocated_spans[k]))
}

/// The bottom of the span above `s` (no span: [`MAX_HEIGHT`]).
fn top(hf: &Heightfield, s: &Span) -> i32 {
    s.next.map_or(MAX_HEIGHT, |n| hf.allocated_spans[n].min as i32)
}

/// `rcMarkWalkableTriangles`: triangles whose unit normal (`(v1 − v0) × (v2 − v0)`) has a Y
/// above `cos(max_slope°)` are walkable; the others (and degenerate ones) are not.
pub fn mark_walkable(vertices: &[Vec3], triangles: &[[u32; 3]], max_slope_deg: f32) -> Vec<AreaType> {
    use rayon::prelude::*;
    let threshold = (max_slope_deg / 180.0 * std::f32::consts::PI).cos();
    triangles
        .par_iter()
        .map(|t| {
            let [v0, v1, v2] = t.map(|i| vertices[i as usize]);
            let (e0, e1) = (v1 - v0, v2 - v0);
            let n = e0.cross(e1);
            let d = 1.0 / (n.x * n.x + n.y * n.y + n.z * n.z).sqrt();
            if n.y * d > threshold {
                AreaType::DEFAULT_WALKABLE
            } else {
                AreaType::NOT_WALKABLE
            }
        })
        .collect()
}

/// `rcCalcBounds`: the box of `vertices` (`None` without any).
pub fn bounds(vertices: &[Vec3]) -> Option<rerecast::Aabb3d> {
    let first = *vertices.first()?;
    let (min, max) = vertices.iter().fold((first, first), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    Some(rerecast::Aabb3d { min, max })
}

/// `rcFilterLowHangingWalkableObstacles`: an unwalkable span whose top is within `climb` of the
/// top of the walkable span right below it (walkable before this filter) becomes walkable.
pub fn filter_low_hanging(hf: &mut Heightfield, climb: i32) {
    let changes = per_column(hf, |hf, first, out| {
        let (mut prev_walkable, mut prev_area, mut prev_max) = (false, AreaType::NOT_WALKABLE, 0i32);
        let mut k = first;
        while let Some(key) = k {
            let s = &hf.allocated_spans[key];
            let (walkable, max) = (s.area.0 != 0, s.max as i32);
            k = s.next;
            if !walkable && prev_walkable && (max - prev_max).abs() <= climb {
                out.push((key, prev_area));
            }
            prev_walkable = walkable;
            prev_area = s.area;
            prev_max = max;
        }
    });
    apply(hf, changes);
}

/// The area changes `f` makes to each column (reading the heightfield as it was), in parallel.
fn per_column(
    hf: &Heightfield,
    f: impl Fn(&Heightfield, Option<SpanKey>, &mut Vec<(SpanKey, AreaType)>) + Sync,
) -> Vec<Vec<(SpanKey, AreaType)>> {
    use rayon::prelude::*;
    hf.spans
        .par_chunks(hf.width.max(1) as usize)
        .map(|row| {
            let mut out = Vec::new();
            for &first in row {
                f(hf, first, &mut out);
            }
            out
        })
        .collect()
}

/// Applies [`per_column`]'s changes.
fn apply(hf: &mut Heightfield, changes: Vec<Vec<(SpanKey, AreaType)>>) {
    for (k, area) in changes.into_iter().flatten() {
        hf.allocated_spans[k].area = area;
    }
}

/// `rcFilterLedgeSpans` (Recast 1.6.0): a walkable span next to a drop deeper than `climb` (within
/// reach: the gap between the two spans exceeds `height`), or whose reachable neighbours' floors
/// differ by more than `climb` (a steep slope), becomes unwalkable; the grid's edge is a drop.
pub fn filter_ledges(hf: &mut Heightfield, height: i32, climb: i32) {
    let (w, h) = (hf.width as i32, hf.height as i32);
    use rayon::prelude::*;
    let hf_ref = &*hf;
    let ledges: Vec<Vec<SpanKey>> = (0..h)
        .into_par_iter()
        .map(|z| {
            let hf = hf_ref;
            let mut ledges = Vec::new();
            for x in 0..w {
                let mut cur = next(hf, hf.spans[(x + z * w) as usize]);
                while let Some((k, s)) = cur {
                    cur = next(hf, s.next);
                    if s.area.0 == 0 {
                        continue;
                    }
                    let bot = s.max as i32;
                    let top = top(hf, s);
                    let mut min_neighbor = MAX_HEIGHT;
                    let (mut acc_min, mut acc_max) = (bot, bot);
                    for (dx, dz) in [(-1, 0), (0, 1), (1, 0), (0, -1)] {
                        let (nx, nz) = (x + dx, z + dz);
                        if nx < 0 || nz < 0 || nx >= w || nz >= h {
                            min_neighbor = min_neighbor.min(-climb - bot);
                            continue;
                        }
                        let first = hf.spans[(nx + nz * w) as usize];
                        // From minus infinity to the first span.
                        let nbot = -climb;
                        let ntop = first.map_or(MAX_HEIGHT, |n| hf.allocated_spans[n].min as i32);
                        if top.min(ntop) - bot.max(nbot) > height {
                            min_neighbor = min_neighbor.min(nbot - bot);
                        }
                        let mut n = next(hf, first);
                        while let Some((_, ns)) = n {
                            let nbot = ns.max as i32;
                            let ntop = self::top(hf, ns);
                            if top.min(ntop) - bot.max(nbot) > height {
                                min_neighbor = min_neighbor.min(nbot - bot);
                                if (nbot - bot).abs() <= climb {
                                    acc_min = acc_min.min(nbot);
                                    acc_max = acc_max.max(nbot);
                                }
                            }
                            n = next(hf, ns.next);
                        }
                    }
                    if min_neighbor < -climb || acc_max - acc_min > climb {
                        ledges.push(k);
                    }
                }
            }
            ledges
        })
        .collect();
    for k in ledges.into_iter().flatten() {
        hf.allocated_spans[k].area = AreaType::NOT_WALKABLE;
    }
}

/// `rcFilterWalkableLowHeightSpans`: spans with less than `height` cells of clearance above them
/// become unwalkable.
pub fn filter_low_height(hf: &mut Heightfield, height: i32) {
    let changes = per_column(hf, |hf, first, out| {
        let mut k = first;
        while let Some(key) = k {
            let s = &hf.allocated_spans[key];
            k = s.next;
            if top(hf, s) - (s.max as i32) < height {
                out.push((key, AreaType::NOT_WALKABLE));
            }
        }
    });
    apply(hf, changes);
}
