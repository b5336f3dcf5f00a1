//! Saving, loading and caching navmeshes, and the navigable surface as triangles (for exporters).
//!
//! File format (little-endian): `b"MNAV"`, version `u32` (1), cache key `u64`, settings JSON
//! (`u32` length + bytes), origin `2×f32`, `nx`, `nz`, node count `u32`s, then per node
//! `x u32, z u32, y f32, clearance f32, 8 links u32`, then `col_start` (`nx·nz+1` u32), islands
//! (`u32` per node) and island sizes (`u32` count + values). Files are written atomically.

use crate::habitat::mesh::{Poly, PolyMesh, WALL};
use crate::navmesh::{NavMesh, Node, NONE};
use crate::settings::{Fidelity, NavSettings};
use crate::Navigator;
use glam::Vec3;
use modnav_core::TriangleSoup;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 4] = b"MNAV";
const VERSION: u32 = 1;

/// The cache key of a navmesh: the triangles it is built from and the settings.
pub fn cache_key(soup: &TriangleSoup, settings: &NavSettings) -> u64 {
    // One FNV-1a stream over the settings' hash, the vertices and the indices.
    let mut h = modnav_core::Fnv1a::default();
    h.write(&settings.hash().to_le_bytes());
    for p in &soup.positions {
        h.write(&p.x.to_le_bytes());
        h.write(&p.y.to_le_bytes());
        h.write(&p.z.to_le_bytes());
    }
    for tri in &soup.triangles {
        for i in tri {
            h.write(&i.to_le_bytes());
        }
    }
    h.finish()
}

/// Serialises a navmesh with its cache key.
pub fn to_bytes(nm: &NavMesh, key: u64) -> Vec<u8> {
    let mut b = Vec::with_capacity(nm.nodes.len() * 48 + 1024);
    let u32s = |b: &mut Vec<u8>, v: u32| b.extend_from_slice(&v.to_le_bytes());
    b.extend_from_slice(MAGIC);
    u32s(&mut b, VERSION);
    b.extend_from_slice(&key.to_le_bytes());
    let s = serde_json::to_vec(&nm.settings).expect("settings serialise");
    u32s(&mut b, s.len() as u32);
    b.extend_from_slice(&s);
    b.extend_from_slice(&nm.origin.0.to_le_bytes());
    b.extend_from_slice(&nm.origin.1.to_le_bytes());
    u32s(&mut b, nm.nx as u32);
    u32s(&mut b, nm.nz as u32);
    u32s(&mut b, nm.nodes.len() as u32);
    for (n, l) in nm.nodes.iter().zip(&nm.links) {
        u32s(&mut b, n.x);
        u32s(&mut b, n.z);
        b.extend_from_slice(&n.y.to_le_bytes());
        b.extend_from_slice(&n.clearance.to_le_bytes());
        for v in l {
            u32s(&mut b, *v);
        }
    }
    for v in &nm.col_start {
        u32s(&mut b, *v);
    }
    for v in &nm.island {
        u32s(&mut b, *v);
    }
    u32s(&mut b, nm.island_sizes.len() as u32);
    for v in &nm.island_sizes {
        u32s(&mut b, *v);
    }
    b
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
    file: &'a Path,
}

impl Reader<'_> {
    fn take(&mut self, n: usize, what: &str) -> Result<&[u8], modnav_core::InputError> {
        let s = self
            .b
            .get(self.at..self.at + n)
            .ok_or_else(|| modnav_core::InputError::new(self.file, what, "more bytes (the file is truncated)"))?;
        self.at += n;
        Ok(s)
    }
    fn u32(&mut self, what: &str) -> Result<u32, modnav_core::InputError> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().expect("4 bytes")))
    }
    fn f32(&mut self, what: &str) -> Result<f32, modnav_core::InputError> {
        Ok(f32::from_le_bytes(self.take(4, what)?.try_into().expect("4 bytes")))
    }
}

/// Reads a navmesh file: the navmesh and its cache key.
pub fn from_bytes(b: &[u8], file: &Path) -> Result<(NavMesh, u64), modnav_core::InputError> {
    use modnav_core::InputError;
    let mut r = Reader { b, at: 0, file };
    if r.take(4, "magic")? != MAGIC {
        return Err(InputError::new(file, "magic", "a modnav navmesh file (MNAV)"));
    }
    let v = r.u32("version")?;
    if v != VERSION {
        return Err(InputError::new(file, "version", format!("version {VERSION}")).found(v));
    }
    let key = u64::from_le_bytes(r.take(8, "key")?.try_into().expect("8 bytes"));
    let sl = r.u32("settings length")? as usize;
    let settings: NavSettings = serde_json::from_slice(r.take(sl, "settings")?)
        .map_err(|e| InputError::new(file, "settings", "NavSettings JSON").found(e))?;
    let origin = (r.f32("origin")?, r.f32("origin")?);
    let (nx, nz, n) = (r.u32("nx")? as usize, r.u32("nz")? as usize, r.u32("node count")? as usize);
    if nx.saturating_mul(nz) > 1 << 28 || n > b.len() / 48 {
        return Err(InputError::new(file, "header", "grid and node counts that fit the file"));
    }
    let mut nodes = Vec::with_capacity(n);
    let mut links = Vec::with_capacity(n);
    for _ in 0..n {
        nodes.push(Node { x: r.u32("node")?, z: r.u32("node")?, y: r.f32("node")?, clearance: r.f32("node")? });
        let mut l = [NONE; 8];
        for v in &mut l {
            *v = r.u32("links")?;
            if *v != NONE && *v as usize >= n {
                return Err(InputError::new(file, "links", format!("node indices < {n}")).found(*v));
            }
        }
        links.push(l);
    }
    let col_start: Vec<u32> = (0..nx * nz + 1).map(|_| r.u32("col_start")).collect::<Result<_, _>>()?;
    if col_start.windows(2).any(|w| w[0] > w[1]) || col_start.last().copied() != Some(n as u32) {
        return Err(InputError::new(file, "col_start", "non-decreasing column offsets ending at the node count"));
    }
    let island: Vec<u32> = (0..n).map(|_| r.u32("islands")).collect::<Result<_, _>>()?;
    let k = r.u32("island count")? as usize;
    if k > n.max(1) {
        return Err(InputError::new(file, "island count", format!("at most {n}")).found(k));
    }
    let island_sizes: Vec<u32> = (0..k).map(|_| r.u32("island sizes")).collect::<Result<_, _>>()?;
    if island.iter().any(|&i| i as usize >= k) {
        return Err(InputError::new(file, "islands", format!("island ids < {k}")));
    }
    Ok((NavMesh { settings, origin, nx, nz, nodes, links, col_start, island, island_sizes }, key))
}

const POLY_MAGIC: &[u8; 4] = b"MNPM";
const POLY_VERSION: u32 = 1;

/// Serialises a `habitat` polygon navmesh with its cache key: `b"MNPM"`, version `u32` (1), key
/// `u64`, settings JSON (`u32` length + bytes), bounds `6×f32`, vertices (`u32` count + `3×f32`
/// each), polygons (`u32` count; per polygon: `u8` vertex count n, n `u32` vertices, n `u32`
/// neighbours (`u32::MAX` = wall), `u16` detail vertex count + `3×f32` each, `u16` detail triangle
/// count + `4×u8` each). Islands are recomputed on load.
pub fn poly_to_bytes(m: &PolyMesh, key: u64) -> Vec<u8> {
    let mut b = Vec::with_capacity(m.polys.len() * 96 + 1024);
    let u32s = |b: &mut Vec<u8>, v: u32| b.extend_from_slice(&v.to_le_bytes());
    let v3 = |b: &mut Vec<u8>, v: Vec3| {
        for c in v.to_array() {
            b.extend_from_slice(&c.to_le_bytes());
        }
    };
    b.extend_from_slice(POLY_MAGIC);
    u32s(&mut b, POLY_VERSION);
    b.extend_from_slice(&key.to_le_bytes());
    let s = serde_json::to_vec(&m.settings).expect("settings serialise");
    u32s(&mut b, s.len() as u32);
    b.extend_from_slice(&s);
    v3(&mut b, m.bounds.0);
    v3(&mut b, m.bounds.1);
    u32s(&mut b, m.verts.len() as u32);
    for v in &m.verts {
        v3(&mut b, *v);
    }
    u32s(&mut b, m.polys.len() as u32);
    for p in &m.polys {
        b.push(p.verts.len() as u8);
        for v in &p.verts {
            u32s(&mut b, *v);
        }
        for n in &p.neis {
            u32s(&mut b, *n);
        }
        b.extend_from_slice(&(p.detail_verts.len() as u16).to_le_bytes());
        for v in &p.detail_verts {
            v3(&mut b, *v);
        }
        b.extend_from_slice(&(p.detail.len() as u16).to_le_bytes());
        for (t, f) in &p.detail {
            b.extend_from_slice(&[t[0], t[1], t[2], *f]);
        }
    }
    b
}

/// A navigator's navmesh file (the format of its fidelity) with its cache key.
pub fn navigator_to_bytes(nav: &Navigator, key: u64) -> Vec<u8> {
    match (nav.cells(), nav.polys()) {
        (Some(nm), _) => to_bytes(nm, key),
        (_, Some(pm)) => poly_to_bytes(pm, key),
        _ => unreachable!("a navigator holds one of the two navmeshes"),
    }
}

/// Reads a polygon navmesh file: the navmesh and its cache key.
pub fn poly_from_bytes(b: &[u8], file: &Path) -> Result<(PolyMesh, u64), modnav_core::InputError> {
    use modnav_core::InputError;
    let mut r = Reader { b, at: 0, file };
    if r.take(4, "magic")? != POLY_MAGIC {
        return Err(InputError::new(file, "magic", "a modnav polygon navmesh file (MNPM)"));
    }
    let v = r.u32("version")?;
    if v != POLY_VERSION {
        return Err(InputError::new(file, "version", format!("version {POLY_VERSION}")).found(v));
    }
    let key = u64::from_le_bytes(r.take(8, "key")?.try_into().expect("8 bytes"));
    let sl = r.u32("settings length")? as usize;
    let settings: NavSettings = serde_json::from_slice(r.take(sl, "settings")?)
        .map_err(|e| InputError::new(file, "settings", "NavSettings JSON").found(e))?;
    let v3 = |r: &mut Reader<'_>, what: &str| -> Result<Vec3, InputError> {
        Ok(Vec3::new(r.f32(what)?, r.f32(what)?, r.f32(what)?))
    };
    let bounds = (v3(&mut r, "bounds")?, v3(&mut r, "bounds")?);
    let nv = r.u32("vertex count")? as usize;
    if nv > b.len() / 12 {
        return Err(InputError::new(file, "vertex count", "a count that fits the file").found(nv));
    }
    let verts: Vec<Vec3> = (0..nv).map(|_| v3(&mut r, "vertices")).collect::<Result<_, _>>()?;
    let np = r.u32("polygon count")? as usize;
    if np > b.len() / 8 {
        return Err(InputError::new(file, "polygon count", "a count that fits the file").found(np));
    }
    let mut polys = Vec::with_capacity(np);
    for i in 0..np {
        let n = r.take(1, "polygon")?[0] as usize;
        if n < 3 {
            return Err(InputError::new(file, format!("polygons[{i}]"), "at least 3 vertices").found(n));
        }
        let pv: Vec<u32> = (0..n).map(|_| r.u32("polygon vertices")).collect::<Result<_, _>>()?;
        let neis: Vec<u32> = (0..n).map(|_| r.u32("polygon neighbours")).collect::<Result<_, _>>()?;
        if pv.iter().any(|&v| v as usize >= nv) || neis.iter().any(|&x| x != WALL && x as usize >= np) {
            return Err(InputError::new(file, format!("polygons[{i}]"), "vertex and neighbour indices in range"));
        }
        let nd = u16::from_le_bytes(r.take(2, "detail vertices")?.try_into().expect("2 bytes")) as usize;
        let detail_verts: Vec<Vec3> = (0..nd).map(|_| v3(&mut r, "detail vertices")).collect::<Result<_, _>>()?;
        let nt = u16::from_le_bytes(r.take(2, "detail triangles")?.try_into().expect("2 bytes")) as usize;
        let mut detail = Vec::with_capacity(nt);
        for _ in 0..nt {
            let t = r.take(4, "detail triangles")?;
            if t[..3].iter().any(|&k| k as usize >= nd) {
                return Err(InputError::new(file, format!("polygons[{i}].detail"), "vertex indices in range"));
            }
            detail.push(([t[0], t[1], t[2]], t[3]));
        }
        polys.push(Poly::new(pv, neis, detail_verts, detail));
    }
    Ok((PolyMesh::new(settings, verts, polys, bounds), key))
}

/// Loads the cached navmesh of `soup` (e.g. `Scene::collision_triangles`) from `dir`, or builds
/// and caches it, with the settings' fidelity (part of the cache key). Returns it and whether it
/// came from the cache.
pub fn load_or_build(
    soup: &TriangleSoup,
    settings: &NavSettings,
    dir: &Path,
) -> Result<(Navigator, bool), crate::NavError> {
    let key = cache_key(soup, settings);
    match settings.fidelity {
        Fidelity::Physical => {
            let path = dir.join(format!("{key:016x}.mnav"));
            if let Ok(bytes) = std::fs::read(&path) {
                match from_bytes(&bytes, &path) {
                    Ok((nm, k)) if k == key && nm.settings == *settings => return Ok((Navigator::new(nm), true)),
                    Ok(_) => tracing::warn!("{}: stale navmesh cache entry, rebuilding", path.display()),
                    Err(e) => tracing::warn!("{e}; rebuilding"),
                }
            }
            let nm = NavMesh::build(soup, settings)?;
            if let Err(e) = modnav_core::write_atomic(&path, &to_bytes(&nm, key)) {
                tracing::warn!("navmesh cache not written: {e}");
            }
            Ok((Navigator::new(nm), false))
        }
        Fidelity::Habitat => {
            let path = dir.join(format!("{key:016x}.mnpm"));
            if let Ok(bytes) = std::fs::read(&path) {
                match poly_from_bytes(&bytes, &path) {
                    Ok((m, k)) if k == key && m.settings == *settings => return Ok((Navigator::habitat(m), true)),
                    Ok(_) => tracing::warn!("{}: stale navmesh cache entry, rebuilding", path.display()),
                    Err(e) => tracing::warn!("{e}; rebuilding"),
                }
            }
            let m = crate::habitat::build(&soup.positions, &soup.triangles, settings)?;
            if let Err(e) = modnav_core::write_atomic(&path, &poly_to_bytes(&m, key)) {
                tracing::warn!("navmesh cache not written: {e}");
            }
            Ok((Navigator::habitat(m), false))
        }
    }
}

/// The default cache folder: [`modnav_core::fs::cache_dir`]`("navmesh")`.
pub fn default_cache_dir() -> PathBuf {
    modnav_core::fs::cache_dir("navmesh")
}

/// The navigable surface as triangles (y up, CCW from above): one quad per cell at its floor
/// height (physical), or the detail triangles of every enabled polygon (habitat).
pub fn surface(nav: &Navigator) -> TriangleSoup {
    let mut m = TriangleSoup::default();
    if let Some(nm) = nav.cells() {
        let cs = nm.settings.cell_size;
        for i in 0..nm.nodes.len() as u32 {
            let c = nm.node_point(i) - Vec3::new(cs / 2.0, 0.0, cs / 2.0);
            m.quad(c, Vec3::new(0.0, 0.0, cs), Vec3::new(cs, 0.0, 0.0));
        }
    }
    if let Some(pm) = nav.polys() {
        for p in pm.polys.iter().filter(|p| p.enabled) {
            for i in 0..p.detail.len() {
                // Detail triangles are clockwise seen from above: reverse them.
                let [a, b, c] = p.tri(i);
                m.extend(&[a, c, b], &[[0, 1, 2]]);
            }
        }
    }
    m
}
