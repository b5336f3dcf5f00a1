//! Building the navigable surface: walkable spans of the heightfield with enough clearance,
//! Recast's three filters, links between neighbouring cells within `agent_max_climb`, erosion by
//! the agent radius (Euclidean, corners rounded), small pieces dropped, islands.

use crate::heightfield::{Heightfield, Span};
use crate::settings::NavSettings;
use crate::NavError;
use glam::Vec3;
use modnav_core::TriangleSoup;
use parry3d::shape::TriMesh;
use serde::{Deserialize, Serialize};
use std::collections::BinaryHeap;

/// Direction offsets (dx, dz): 0..4 orthogonal (+x, +z, −x, −z), 4..8 diagonal.
pub const DIRS: [(i32, i32); 8] = [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];
/// No link.
pub const NONE: u32 = u32::MAX;

/// One navigable cell: a floor height in a column.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// Column x.
    pub x: u32,
    /// Column z.
    pub z: u32,
    /// Floor height.
    pub y: f32,
    /// Free height above the floor.
    pub clearance: f32,
}

/// The navigable surface.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NavMesh {
    /// Settings it was built with.
    pub settings: NavSettings,
    /// World XZ of the corner of column (0, 0).
    pub origin: (f32, f32),
    /// Columns along x.
    pub nx: usize,
    /// Columns along z.
    pub nz: usize,
    /// Navigable cells.
    pub nodes: Vec<Node>,
    /// Per node, the linked neighbour in each of [`DIRS`] (or [`NONE`]).
    pub links: Vec<[u32; 8]>,
    /// `col_start[c]..col_start[c+1]` are the nodes of column `c = z·nx + x`, bottom-up.
    pub col_start: Vec<u32>,
    /// Island id per node (0-based; islands sorted by decreasing size).
    pub island: Vec<u32>,
    /// Node count per island.
    pub island_sizes: Vec<u32>,
}

impl NavMesh {
    /// Builds the navmesh of a triangle soup (e.g. `Scene::collision_triangles`) with `settings`.
    pub fn build(soup: &TriangleSoup, settings: &NavSettings) -> Result<Self, NavError> {
        Self::from_triangles(&soup.positions, &soup.triangles, settings)
    }

    /// Builds the navmesh of raw triangles (counter-clockwise seen from the walkable side).
    pub fn from_triangles(vertices: &[Vec3], triangles: &[[u32; 3]], settings: &NavSettings) -> Result<Self, NavError> {
        settings.validate().map_err(|e| NavError::Settings(e.to_string()))?;
        let cos_slope = settings.agent_max_slope.to_radians().cos();
        let mut tris = Vec::with_capacity(triangles.len());
        let mut walkable = Vec::with_capacity(triangles.len());
        for &t in triangles {
            if t.iter().any(|&i| i as usize >= vertices.len()) {
                continue;
            }
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                continue;
            }
            let n = (b - a).cross(c - a);
            let len = n.length();
            if len < 1e-12 {
                continue; // degenerate
            }
            tris.push(t);
            walkable.push(n.y / len >= cos_slope);
        }
        if tris.is_empty() {
            return Err(NavError::NoSurface("no usable triangles".into()));
        }
        let mesh =
            TriMesh::new(vertices.to_vec(), tris).map_err(|e| NavError::NoSurface(format!("triangle mesh: {e:?}")))?;
        let hf = Heightfield::build(&mesh, &walkable, settings.cell_size, settings.agent_max_climb);
        let nm = Self::from_heightfield(&hf, settings);
        if nm.nodes.is_empty() {
            return Err(NavError::NoSurface(format!(
                "no navigable point with agent height {} m, radius {} m, max climb {} m, max slope {}°",
                settings.agent_height, settings.agent_radius, settings.agent_max_climb, settings.agent_max_slope
            )));
        }
        Ok(nm)
    }

    fn from_heightfield(hf: &Heightfield, s: &NavSettings) -> Self {
        let (nx, nz) = (hf.nx, hf.nz);
        let climb = s.agent_max_climb;
        // 1. Candidate floors per column: walkable tops with clearance, after the filters.
        let mut cand: Vec<Vec<Node>> = vec![Vec::new(); nx * nz];
        let mut walk: Vec<Vec<bool>> = hf.columns.iter().map(|c| c.iter().map(|s| s.walkable).collect()).collect();
        if s.filter_low_hanging_obstacles {
            for (col, w) in hf.columns.iter().zip(&mut walk) {
                for i in 1..col.len() {
                    if !w[i] && w[i - 1] && col[i].ymax - col[i - 1].ymax <= climb {
                        w[i] = true;
                    }
                }
            }
        }
        let ceiling = |col: &[Span], i: usize| col.get(i + 1).map(|n| n.ymin).unwrap_or(f32::INFINITY);
        if s.filter_ledge_spans {
            let mut ledge = walk.clone();
            for z in 0..nz {
                for x in 0..nx {
                    let col = &hf.columns[z * nx + x];
                    for i in 0..col.len() {
                        if !walk[z * nx + x][i] {
                            continue;
                        }
                        let (bot, top) = (col[i].ymax, ceiling(col, i));
                        let mut minh = f32::INFINITY;
                        let (mut asmin, mut asmax) = (bot, bot);
                        for &(dx, dz) in &DIRS[..4] {
                            let (ax, az) = (x as i32 + dx, z as i32 + dz);
                            if ax < 0 || az < 0 || ax >= nx as i32 || az >= nz as i32 {
                                minh = minh.min(-climb - 1.0);
                                continue;
                            }
                            let ncol = &hf.columns[az as usize * nx + ax as usize];
                            // The gap below the neighbour's first span, then above each span.
                            let first_bot = ncol.first().map(|n| n.ymin).unwrap_or(f32::INFINITY);
                            let gaps = std::iter::once((hf.ymin - 10.0, first_bot))
                                .chain((0..ncol.len()).map(|j| (ncol[j].ymax, ceiling(ncol, j))));
                            for (nbot, ntop) in gaps {
                                if top.min(ntop) - bot.max(nbot) > s.agent_height {
                                    minh = minh.min(nbot - bot);
                                    if (nbot - bot).abs() <= climb {
                                        asmin = asmin.min(nbot);
                                        asmax = asmax.max(nbot);
                                    }
                                }
                            }
                        }
                        if minh < -climb || asmax - asmin > climb {
                            ledge[z * nx + x][i] = false;
                        }
                    }
                }
            }
            walk = ledge;
        }
        for (c, col) in hf.columns.iter().enumerate() {
            for i in 0..col.len() {
                let clear = ceiling(col, i) - col[i].ymax;
                if walk[c][i] && (!s.filter_walkable_low_height_spans || clear >= s.agent_height) {
                    cand[c].push(Node { x: (c % nx) as u32, z: (c / nx) as u32, y: col[i].ymax, clearance: clear });
                }
            }
        }
        // 2. Links (orthogonal; diagonals only when both orthogonal steps exist).
        let (nodes, col_start) = flatten(&cand);
        let mut links = vec![[NONE; 8]; nodes.len()];
        let find = |nodes: &[Node], col_start: &[u32], n: &Node, ax: i32, az: i32| -> u32 {
            if ax < 0 || az < 0 || ax >= nx as i32 || az >= nz as i32 {
                return NONE;
            }
            let c = az as usize * nx + ax as usize;
            let mut best = (NONE, f32::INFINITY);
            for j in col_start[c]..col_start[c + 1] {
                let m = &nodes[j as usize];
                let dh = (m.y - n.y).abs();
                let gap = (n.y + n.clearance).min(m.y + m.clearance) - n.y.max(m.y);
                if dh <= climb && gap >= s.agent_height.min(n.clearance).min(m.clearance) && dh < best.1 {
                    best = (j, dh);
                }
            }
            best.0
        };
        for (i, n) in nodes.iter().enumerate() {
            for d in 0..4 {
                links[i][d] = find(&nodes, &col_start, n, n.x as i32 + DIRS[d].0, n.z as i32 + DIRS[d].1);
            }
        }
        for i in 0..nodes.len() {
            for d in 4..8 {
                let (dx, dz) = DIRS[d];
                let ox = links[i][if dx > 0 { 0 } else { 2 }];
                let oz = links[i][if dz > 0 { 1 } else { 3 }];
                if ox == NONE || oz == NONE {
                    continue;
                }
                let n = nodes[i];
                let t = find(&nodes, &col_start, &n, n.x as i32 + dx, n.z as i32 + dz);
                // Both two-step routes must arrive at the same diagonal node.
                let via_x = links[ox as usize][if dz > 0 { 1 } else { 3 }];
                let via_z = links[oz as usize][if dx > 0 { 0 } else { 2 }];
                if t != NONE && via_x == t && via_z == t {
                    links[i][d] = t;
                }
            }
        }
        let mut nm = NavMesh {
            settings: *s,
            origin: hf.origin,
            nx,
            nz,
            nodes,
            links,
            col_start,
            island: Vec::new(),
            island_sizes: Vec::new(),
        };
        // 3. Erosion by the agent radius, then 4. small pieces dropped, then islands.
        let keep = nm.erosion_mask();
        nm = nm.retain(&keep);
        let min_cells = (s.region_min_size * s.region_min_size) as usize;
        let (comp, sizes) = nm.components();
        let keep: Vec<bool> = comp.iter().map(|&c| sizes[c as usize] as usize >= min_cells).collect();
        nm = nm.retain(&keep);
        let (comp, sizes) = nm.components();
        // Islands sorted by decreasing size (ties by first node), so island 0 is the largest.
        let mut order: Vec<u32> = (0..sizes.len() as u32).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(sizes[i as usize]));
        let mut rank = vec![0u32; sizes.len()];
        for (r, &i) in order.iter().enumerate() {
            rank[i as usize] = r as u32;
        }
        nm.island = comp.iter().map(|&c| rank[c as usize]).collect();
        nm.island_sizes = order.iter().map(|&i| sizes[i as usize]).collect();
        nm
    }

    /// Nodes to keep after eroding by the agent radius: those whose cell centre lies at least
    /// `agent_radius` (Euclidean, horizontal) from the border of the walkable cells. The border is
    /// every cell edge without an orthogonal link and every cell corner without its diagonal link
    /// (a convex obstacle corner), so corners are rounded by the radius as the agent's disc sweeps
    /// them. Distances come from nearest-border-point propagation over the links (a vector distance
    /// transform), exact for straight walls and corners.
    fn erosion_mask(&self) -> Vec<bool> {
        let r = self.settings.agent_radius;
        if r <= 0.0 {
            return vec![true; self.nodes.len()];
        }
        let cs = self.settings.cell_size;
        let n = self.nodes.len();
        let centre = |i: usize| {
            let nd = self.nodes[i];
            (self.origin.0 + (nd.x as f32 + 0.5) * cs, self.origin.1 + (nd.z as f32 + 0.5) * cs)
        };
        let mut dist = vec![f32::INFINITY; n];
        let mut nearest = vec![(0f32, 0f32); n];
        let mut heap = BinaryHeap::new();
        for i in 0..n {
            let (cx, cz) = centre(i);
            let l = &self.links[i];
            for (d, &(dx, dz)) in DIRS.iter().enumerate() {
                if l[d] != NONE {
                    continue;
                }
                // Missing orthogonal link: the shared edge (its midpoint is the nearest point to
                // this centre); missing diagonal with both orthogonal links: the shared corner.
                let is_diag = d >= 4;
                if is_diag && (l[if dx > 0 { 0 } else { 2 }] == NONE || l[if dz > 0 { 1 } else { 3 }] == NONE) {
                    continue;
                }
                let p = (cx + dx as f32 * 0.5 * cs, cz + dz as f32 * 0.5 * cs);
                let dd = (p.0 - cx).hypot(p.1 - cz);
                if dd < dist[i] {
                    dist[i] = dd;
                    nearest[i] = p;
                }
            }
            if dist[i].is_finite() {
                heap.push(std::cmp::Reverse((dist[i].to_bits(), i as u32)));
            }
        }
        let limit = r + 2.0 * cs;
        while let Some(std::cmp::Reverse((dk, i))) = heap.pop() {
            let i = i as usize;
            if f32::from_bits(dk) > dist[i] {
                continue;
            }
            let p = nearest[i];
            for &j in &self.links[i] {
                if j == NONE {
                    continue;
                }
                let j = j as usize;
                let (cx, cz) = centre(j);
                let dd = (p.0 - cx).hypot(p.1 - cz);
                if dd < dist[j] - 1e-6 && dd <= limit {
                    dist[j] = dd;
                    nearest[j] = p;
                    heap.push(std::cmp::Reverse((dd.to_bits(), j as u32)));
                }
            }
        }
        dist.iter().map(|&d| d >= r - 1e-5).collect()
    }

    fn retain(self, keep: &[bool]) -> NavMesh {
        let mut remap = vec![NONE; self.nodes.len()];
        let mut nodes = Vec::new();
        let mut col_start = vec![0u32; self.nx * self.nz + 1];
        for c in 0..self.nx * self.nz {
            for i in self.col_start[c]..self.col_start[c + 1] {
                if keep[i as usize] {
                    remap[i as usize] = nodes.len() as u32;
                    nodes.push(self.nodes[i as usize]);
                }
            }
            col_start[c + 1] = nodes.len() as u32;
        }
        let mut links = vec![[NONE; 8]; nodes.len()];
        for (i, l) in self.links.iter().enumerate() {
            if remap[i] == NONE {
                continue;
            }
            for d in 0..8 {
                links[remap[i] as usize][d] = if l[d] == NONE { NONE } else { remap[l[d] as usize] };
            }
        }
        // A diagonal link survives only while both orthogonal steps do.
        for l in &mut links {
            for (d, &(dx, dz)) in DIRS.iter().enumerate().skip(4) {
                if l[if dx > 0 { 0 } else { 2 }] == NONE || l[if dz > 0 { 1 } else { 3 }] == NONE {
                    l[d] = NONE;
                }
            }
        }
        NavMesh { nodes, links, col_start, island: Vec::new(), island_sizes: Vec::new(), ..self }
    }

    /// Connected components over links: (component per node, sizes).
    fn components(&self) -> (Vec<u32>, Vec<u32>) {
        let mut comp = vec![NONE; self.nodes.len()];
        let mut sizes = Vec::new();
        let mut stack = Vec::new();
        for s in 0..self.nodes.len() {
            if comp[s] != NONE {
                continue;
            }
            let id = sizes.len() as u32;
            let mut size = 0;
            comp[s] = id;
            stack.push(s as u32);
            while let Some(i) = stack.pop() {
                size += 1;
                for &j in &self.links[i as usize] {
                    if j != NONE && comp[j as usize] == NONE {
                        comp[j as usize] = id;
                        stack.push(j);
                    }
                }
            }
            sizes.push(size);
        }
        (comp, sizes)
    }

    /// World position of a node's cell centre on its floor.
    pub fn node_point(&self, i: u32) -> Vec3 {
        let n = self.nodes[i as usize];
        let cs = self.settings.cell_size;
        Vec3::new(self.origin.0 + (n.x as f32 + 0.5) * cs, n.y, self.origin.1 + (n.z as f32 + 0.5) * cs)
    }

    /// Number of islands.
    pub fn num_islands(&self) -> usize {
        self.island_sizes.len()
    }

    /// Horizontal area of island `i` (m²).
    pub fn island_area(&self, i: usize) -> f32 {
        self.island_sizes.get(i).map(|&n| n as f32 * self.settings.cell_size * self.settings.cell_size).unwrap_or(0.0)
    }

    /// Total navigable horizontal area (m²).
    pub fn area(&self) -> f32 {
        self.nodes.len() as f32 * self.settings.cell_size * self.settings.cell_size
    }

    /// Heap bytes of the navmesh.
    pub fn heap_bytes(&self) -> usize {
        self.nodes.len() * (std::mem::size_of::<Node>() + 32 + 4) + self.col_start.len() * 4
    }
}

fn flatten(cand: &[Vec<Node>]) -> (Vec<Node>, Vec<u32>) {
    let mut nodes = Vec::new();
    let mut col_start = Vec::with_capacity(cand.len() + 1);
    col_start.push(0);
    for c in cand {
        nodes.extend_from_slice(c);
        col_start.push(nodes.len() as u32);
    }
    (nodes, col_start)
}
