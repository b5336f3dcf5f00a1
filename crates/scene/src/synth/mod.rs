//! The synthetic apartment generator (`modnav scene gen`): rooms on a grid with walls, doorways,
//! floors and ceilings, optionally a second floor joined by a ramp, furnished from parametric
//! parts with long-tail names, written as a complete Habitat scene dataset that goes through the
//! same loader as HSSD (stage GLB, object GLBs + configs, scene instance, dataset config,
//! lexicon, `objects.csv`, `semantic_config`). The same seed gives the same bytes.
//!
//! Frame: Y up; the apartment spans `x ∈ [0, W]`, `z ∈ [0, D]`; each storey is 2.8 m
//! (floor top at `y = 2.8·level`, ceiling 2.6 m above it). With two floors a ramp corridor runs
//! along the north side (`z ∈ [−1.7, 0]`) from the ground floor to the first floor.

pub mod furniture;
pub mod geometry;
pub mod glb_writer;
pub mod heldout;
pub mod textures;

use crate::error::Result;
use furniture::{Kind, Template};
use geometry::MeshBuilder;
use glam::{Mat4, Quat, Vec3};
use glb_writer::{write_glb, GlbMaterial};
use modnav_core::write_atomic;
use modnav_core::{frame::quat_to_scene_instance, InputError, Rng};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use textures::Pattern;

/// Storey height (floor to floor), metres.
pub const STOREY: f32 = 2.8;
/// Ceiling height above a floor, metres.
pub const CEILING: f32 = 2.6;
/// Wall thickness, metres.
pub const WALL: f32 = 0.1;
/// Door width and height, metres.
pub const DOOR: (f32, f32) = (0.9, 2.1);
/// Dataset config file name the generator writes.
pub const DATASET_CONFIG: &str = "modnav-synth.scene_dataset_config.json";

/// Generator options.
#[derive(Debug, Clone)]
pub struct GenOptions {
    /// Seed: same seed, same bytes.
    pub seed: u64,
    /// Number of rooms per floor (1..=16).
    pub rooms: u32,
    /// Number of floors (1 or 2).
    pub floors: u32,
    /// Tessellation of stage faces (k×k quads per face; 1 = plain boxes). Raises triangle counts for benchmarks.
    pub detail: u32,
}

impl Default for GenOptions {
    fn default() -> Self {
        Self { seed: 0, rooms: 4, floors: 1, detail: 1 }
    }
}

/// What the generator wrote.
#[derive(Debug, Clone)]
pub struct GenReport {
    /// Scene name (`synth_<seed>`).
    pub scene: String,
    /// The scene instance file.
    pub scene_instance: PathBuf,
    /// The dataset config file.
    pub dataset_config: PathBuf,
    /// Object instances placed.
    pub objects: usize,
    /// Stage triangles.
    pub stage_triangles: usize,
}

#[derive(Debug, Clone, Copy)]
struct Room {
    x0: f32,
    x1: f32,
    z0: f32,
    z1: f32,
    level: u32,
    label: &'static str,
}

/// A wall opening: interval along the wall and vertical range.
type Hole = (f32, f32, f32, f32);

/// A wall: the plane `x = at` (`along_z`) or `z = at`, from `from` to `to` along it, for `y ∈ [y0, y1]`.
#[derive(Clone, Copy)]
struct Wall {
    along_z: bool,
    at: f32,
    from: f32,
    to: f32,
    y0: f32,
    y1: f32,
}

/// Adds `w` minus `holes` as boxes.
fn wall(m: &mut MeshBuilder, w: Wall, holes: &[Hole], k: u32) {
    let Wall { along_z, at: c, from: a, to: b, y0, y1 } = w;
    let mut cuts = vec![a, b];
    for h in holes {
        cuts.push(h.0.clamp(a, b));
        cuts.push(h.1.clamp(a, b));
    }
    cuts.sort_by(|p, q| p.total_cmp(q));
    cuts.dedup();
    for w in cuts.windows(2) {
        let (s0, s1) = (w[0], w[1]);
        if s1 - s0 < 1e-4 {
            continue;
        }
        let mid = 0.5 * (s0 + s1);
        let mut spans = vec![(y0, y1)];
        for h in holes.iter().filter(|h| h.0 <= mid && mid <= h.1) {
            spans = spans
                .into_iter()
                .flat_map(|(lo, hi)| [(lo, hi.min(h.2)), (lo.max(h.3), hi)])
                .filter(|(lo, hi)| hi - lo > 1e-4)
                .collect();
        }
        for (lo, hi) in spans {
            let (min, max) = if along_z {
                (Vec3::new(c - WALL / 2.0, lo, s0), Vec3::new(c + WALL / 2.0, hi, s1))
            } else {
                (Vec3::new(s0, lo, c - WALL / 2.0), Vec3::new(s1, hi, c + WALL / 2.0))
            };
            m.aabox(min, max, k);
        }
    }
}

/// Builds wall `w`; an interior wall gets a doorway at a random place along it, and the floor in
/// front of the doorway on both sides is kept free of furniture.
fn edge(m: &mut MeshBuilder, w: Wall, interior: bool, rng: &mut Rng, keepout: &mut Vec<[f32; 5]>, level: u32, k: u32) {
    let mut holes = Vec::new();
    if interior {
        let (a, b) = door_at(rng, w.from, w.to);
        keepout.push(if w.along_z {
            [w.at - 1.0, a - 0.15, w.at + 1.0, b + 0.15, level as f32]
        } else {
            [a - 0.15, w.at - 1.0, b + 0.15, w.at + 1.0, level as f32]
        });
        holes.push((a, b, w.y0, w.y0 + DOOR.1));
    }
    wall(m, w, &holes, k);
}

struct Stage {
    floor: MeshBuilder,
    walls: MeshBuilder,
    ceiling: MeshBuilder,
    ramp: MeshBuilder,
}

fn door_at(rng: &mut Rng, a: f32, b: f32) -> (f32, f32) {
    let lo = a + 0.3;
    let hi = (b - 0.3 - DOOR.0).max(lo);
    let s = rng.range(lo, hi + 1e-3).min(hi);
    (s, s + DOOR.0)
}

/// Lays out rooms and builds the stage geometry; returns rooms and door keep-out boxes (x0,z0,x1,z1,level).
fn layout(opts: &GenOptions, rng: &mut Rng) -> (Vec<Room>, Stage, Vec<[f32; 5]>, f32, f32) {
    let n = opts.rooms.clamp(1, 16) as usize;
    let cols = (n as f32).sqrt().ceil() as usize;
    let rows = n.div_ceil(cols);
    let mut widths: Vec<f32> = (0..cols).map(|_| rng.range(3.5, 5.5)).collect();
    let depths: Vec<f32> = (0..rows).map(|_| rng.range(3.5, 5.0)).collect();
    let w_total: f32 = widths.iter().sum();
    if opts.floors > 1 && w_total < 7.5 {
        for w in &mut widths {
            *w *= 7.5 / w_total;
        }
    }
    let xs: Vec<f32> = std::iter::once(0.0)
        .chain(widths.iter().scan(0.0, |s, w| {
            *s += w;
            Some(*s)
        }))
        .collect();
    let zs: Vec<f32> = std::iter::once(0.0)
        .chain(depths.iter().scan(0.0, |s, d| {
            *s += d;
            Some(*s)
        }))
        .collect();
    let (w_total, d_total) = (xs[cols], zs[rows]);
    let occupied = |c: usize, r: usize| r * cols + c < n;
    let labels = ["living room", "kitchen", "bedroom", "study", "bedroom", "dining room", "office", "bedroom"];
    let k = opts.detail.max(1);
    let mut st = Stage {
        floor: MeshBuilder::default(),
        walls: MeshBuilder::default(),
        ceiling: MeshBuilder::default(),
        ramp: MeshBuilder::default(),
    };
    let mut rooms = Vec::new();
    let mut keepout = Vec::new();
    let floors = opts.floors.clamp(1, 2);
    for level in 0..floors {
        let y = level as f32 * STOREY;
        for r in 0..rows {
            for c in 0..cols {
                if !occupied(c, r) {
                    continue;
                }
                let room = Room {
                    x0: xs[c],
                    x1: xs[c + 1],
                    z0: zs[r],
                    z1: zs[r + 1],
                    level,
                    label: labels[(r * cols + c + level as usize * 3) % labels.len()],
                };
                rooms.push(room);
                st.floor.aabox(Vec3::new(room.x0, y - 0.1, room.z0), Vec3::new(room.x1, y, room.z1), k);
                if level + 1 < floors {
                    // Under another storey: the ceiling is that storey's slab.
                    st.ceiling.aabox(
                        Vec3::new(room.x0, y + CEILING, room.z0),
                        Vec3::new(room.x1, y + STOREY - 0.1, room.z1),
                        k,
                    );
                } else {
                    // Top storey: a single downward-facing ceiling, as HSSD stages have, so the
                    // roof is not a walkable surface.
                    let (u, v) = (Vec3::new(room.x1 - room.x0, 0.0, 0.0), Vec3::new(0.0, 0.0, room.z1 - room.z0));
                    st.ceiling.quad(Vec3::new(room.x0, y + CEILING, room.z0), u, v, k);
                }
                // East edge (x = x1) and south edge (z = z1): interior with a door, or exterior.
                let east = Wall { along_z: true, at: room.x1, from: room.z0, to: room.z1, y0: y, y1: y + CEILING };
                edge(&mut st.walls, east, c + 1 < cols && occupied(c + 1, r), rng, &mut keepout, level, k);
                let south = Wall { along_z: false, at: room.z1, from: room.x0, to: room.x1, y0: y, y1: y + CEILING };
                edge(&mut st.walls, south, r + 1 < rows && occupied(c, r + 1), rng, &mut keepout, level, k);
                if c == 0 {
                    wall(
                        &mut st.walls,
                        Wall { along_z: true, at: 0.0, from: room.z0, to: room.z1, y0: y, y1: y + CEILING },
                        &[],
                        k,
                    );
                }
                if r == 0 {
                    // North edge: doors to the ramp corridor when there are two floors.
                    let mut holes = Vec::new();
                    if floors == 2 && c == 0 && level == 0 {
                        holes.push((0.2, 0.2 + DOOR.0, y, y + DOOR.1));
                        keepout.push([0.05, -1.7, 1.25, 1.0, 0.0]);
                    }
                    if floors == 2 && c == cols - 1 && level == 1 {
                        holes.push((w_total - 0.2 - DOOR.0, w_total - 0.2, y, y + DOOR.1));
                        keepout.push([w_total - 1.25, -1.7, w_total - 0.05, 1.0, 1.0]);
                    }
                    wall(
                        &mut st.walls,
                        Wall { along_z: false, at: 0.0, from: room.x0, to: room.x1, y0: y, y1: y + CEILING },
                        &holes,
                        k,
                    );
                }
            }
        }
    }
    if floors == 2 {
        // Ramp corridor along the north side: bottom landing, ramp, top landing.
        let (z0, z1) = (-1.7, 0.0);
        let landing = 1.3;
        st.floor.aabox(Vec3::new(0.0, -0.1, z0), Vec3::new(w_total, 0.0, z1), k);
        st.floor.aabox(Vec3::new(w_total - landing, STOREY - 0.2, z0), Vec3::new(w_total, STOREY, z1), k);
        let run = w_total - 2.0 * landing;
        let angle = (STOREY / run).atan();
        let len = (run * run + STOREY * STOREY).sqrt();
        let m = Mat4::from_translation(Vec3::new(landing, 0.0, 0.0)) * Mat4::from_rotation_z(angle);
        st.ramp.oriented_box(
            m,
            Vec3::new(-0.05, -0.15, z0 + WALL / 2.0),
            Vec3::new(len + 0.05, 0.0, z1 - WALL / 2.0),
            k,
        );
        wall(
            &mut st.walls,
            Wall { along_z: false, at: z0, from: 0.0, to: w_total, y0: 0.0, y1: 2.0 * STOREY - 0.2 },
            &[],
            k,
        );
        wall(&mut st.walls, Wall { along_z: true, at: 0.0, from: z0, to: z1, y0: 0.0, y1: 2.0 * STOREY - 0.2 }, &[], k);
        wall(
            &mut st.walls,
            Wall { along_z: true, at: w_total, from: z0, to: z1, y0: 0.0, y1: 2.0 * STOREY - 0.2 },
            &[],
            k,
        );
        st.ceiling.quad(
            Vec3::new(0.0, 2.0 * STOREY - 0.2, z0),
            Vec3::new(w_total, 0.0, 0.0),
            Vec3::new(0.0, 0.0, z1 - z0),
            k,
        );
        // The gap between storeys above the corridor's inner wall.
        wall(&mut st.walls, Wall { along_z: false, at: z1, from: 0.0, to: w_total, y0: CEILING, y1: STOREY }, &[], k);
    }
    (rooms, st, keepout, w_total, d_total)
}

struct Placed {
    template: Template,
    id: String,
    translation: Vec3,
    yaw: f32,
}

fn overlaps(a: &[f32; 5], b: &[f32; 5]) -> bool {
    a[4] == b[4] && a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Template id: 40 hex characters (HSSD object ids are SHA-1-like), stable for kind + variant.
fn template_id(kind: Kind, variant: u32) -> String {
    let mut h: [u64; 3] = [0xcbf2_9ce4_8422_2325, 0x8422_2325_cbf2_9ce4, 0x1234_5678_9abc_def0];
    for (i, hh) in h.iter_mut().enumerate() {
        for b in format!("{}#{variant}#{i}", kind.category()).bytes() {
            *hh = (*hh ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{:016x}{:016x}{:08x}", h[0], h[1], h[2] as u32)
}

fn furnish(rooms: &[Room], keepout: &[[f32; 5]], rng: &mut Rng) -> Vec<Placed> {
    let mut placed = Vec::new();
    let mut taken: Vec<[f32; 5]> = keepout.to_vec();
    let margin = 0.05;
    for room in rooms {
        let y = room.level as f32 * STOREY;
        let kinds: Vec<Kind> = match room.label {
            "living room" => {
                vec![Kind::Couch, Kind::Table, Kind::Shelves, Kind::PottedPlant, Kind::TableLamp, Kind::Rug]
            }
            "kitchen" => vec![Kind::Fridge, Kind::Table, Kind::Chair, Kind::Chair, Kind::Shelves, Kind::PottedPlant],
            "bedroom" => vec![Kind::Bed, Kind::ChestOfDrawers, Kind::TableLamp, Kind::Rug, Kind::PottedPlant],
            "dining room" => vec![Kind::Table, Kind::Chair, Kind::Chair, Kind::Shelves, Kind::Rug],
            _ => vec![Kind::Table, Kind::Chair, Kind::Shelves, Kind::TableLamp, Kind::PottedPlant],
        };
        let mut surfaces: Vec<(Vec3, Vec3, f32)> = Vec::new(); // (centre, half extents xz, yaw)
        for kind in kinds {
            let variant = rng.below(3) as u32;
            let t = furniture::build(kind, variant);
            let size = t.size;
            for _attempt in 0..30 {
                // Against a wall (side 0..4) facing into the room, or free-standing for rugs.
                let (cx, cz, yaw, hx, hz) = if kind == Kind::Rug {
                    let cx = rng.range(
                        room.x0 + size.x / 2.0 + 0.3,
                        (room.x1 - size.x / 2.0 - 0.3).max(room.x0 + size.x / 2.0 + 0.31),
                    );
                    let cz = rng.range(
                        room.z0 + size.z / 2.0 + 0.3,
                        (room.z1 - size.z / 2.0 - 0.3).max(room.z0 + size.z / 2.0 + 0.31),
                    );
                    (cx, cz, 0.0, size.x / 2.0, size.z / 2.0)
                } else {
                    let side = rng.below(4);
                    let gap = WALL / 2.0 + 0.02;
                    let along = |lo: f32, hi: f32, half: f32, r: &mut Rng| {
                        r.range(lo + half + gap, (hi - half - gap).max(lo + half + gap + 1e-3))
                    };
                    match side {
                        0 => (
                            along(room.x0, room.x1, size.x / 2.0, rng),
                            room.z0 + gap + size.z / 2.0,
                            std::f32::consts::PI,
                            size.x / 2.0,
                            size.z / 2.0,
                        ),
                        1 => (
                            along(room.x0, room.x1, size.x / 2.0, rng),
                            room.z1 - gap - size.z / 2.0,
                            0.0,
                            size.x / 2.0,
                            size.z / 2.0,
                        ),
                        2 => (
                            room.x0 + gap + size.z / 2.0,
                            along(room.z0, room.z1, size.x / 2.0, rng),
                            -std::f32::consts::FRAC_PI_2,
                            size.z / 2.0,
                            size.x / 2.0,
                        ),
                        _ => (
                            room.x1 - gap - size.z / 2.0,
                            along(room.z0, room.z1, size.x / 2.0, rng),
                            std::f32::consts::FRAC_PI_2,
                            size.z / 2.0,
                            size.x / 2.0,
                        ),
                    }
                };
                let rect = [cx - hx - margin, cz - hz - margin, cx + hx + margin, cz + hz + margin, room.level as f32];
                let inside = rect[0] >= room.x0 && rect[2] <= room.x1 && rect[1] >= room.z0 && rect[3] <= room.z1;
                // Rugs are flat: they block nothing and only avoid other rugs.
                let clash = if kind == Kind::Rug { false } else { taken.iter().any(|t| overlaps(t, &rect)) };
                if !inside || clash {
                    continue;
                }
                if kind != Kind::Rug {
                    // Keep a 0.6 m walkway in front of every piece.
                    taken.push(rect);
                }
                if let Some(h) = kind.surface_height(size) {
                    surfaces.push((Vec3::new(cx, y + h, cz), Vec3::new(hx, 0.0, hz), yaw));
                }
                placed.push(Placed {
                    id: template_id(kind, variant),
                    template: t,
                    translation: Vec3::new(cx, y, cz),
                    yaw,
                });
                break;
            }
        }
        // Small long-tail objects on surfaces.
        let smalls =
            [Kind::AlarmClock, Kind::Vase, Kind::Bottle, Kind::Bowl, Kind::Book, Kind::Drinkware, Kind::Laptop];
        for (c, half, yaw) in surfaces {
            let count = 1 + rng.below(2);
            for _ in 0..count {
                let kind = *rng.pick(&smalls);
                let variant = rng.below(3) as u32;
                let t = furniture::build(kind, variant);
                let (mx, mz) = ((half.x - t.size.x / 2.0 - 0.03).max(0.0), (half.z - t.size.z / 2.0 - 0.03).max(0.0));
                let p = Vec3::new(c.x + rng.range(-mx, mx + 1e-4), c.y, c.z + rng.range(-mz, mz + 1e-4));
                placed.push(Placed {
                    id: template_id(kind, variant),
                    template: t,
                    translation: p,
                    yaw: yaw + rng.range(-0.5, 0.5),
                });
            }
        }
    }
    placed
}

fn pretty(v: &Value) -> Vec<u8> {
    let mut s = serde_json::to_vec_pretty(v).expect("json");
    s.push(b'\n');
    s
}

fn csv_field(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Generates one scene into `out` (a dataset folder; other scenes already there are kept), with
/// the held-out retrieval catalogue of its long-tail descriptions (`heldout/`).
pub fn generate(opts: &GenOptions, out: &Path) -> Result<GenReport> {
    if !(1..=2).contains(&opts.floors) {
        return Err(InputError::new("", "--floors", "1 or 2").found(opts.floors).into());
    }
    if !(1..=16).contains(&opts.rooms) {
        return Err(InputError::new("", "--rooms", "1 to 16 rooms").found(opts.rooms).into());
    }
    let mut rng = Rng::stream(opts.seed, "layout");
    let scene = format!("synth_{}", opts.seed);
    let (rooms, stage, keepout, _w, _d) = layout(opts, &mut rng);
    let mut frng = Rng::stream(opts.seed, "furniture");
    let placed = furnish(&rooms, &keepout, &mut frng);

    // Stage GLB.
    let mut trng = Rng::stream(opts.seed, "textures");
    let stage_mats = vec![
        GlbMaterial {
            name: "floor planks".into(),
            base_color: [1.0; 4],
            texture_png: Some(textures::render(Pattern::Planks, [168, 120, 72], [96, 64, 36], 64, &mut trng)),
        },
        GlbMaterial {
            name: "wall plaster".into(),
            base_color: [1.0; 4],
            texture_png: Some(textures::render(Pattern::Speckle, [226, 220, 206], [196, 188, 170], 64, &mut trng)),
        },
        GlbMaterial { name: "ceiling".into(), base_color: [0.9, 0.9, 0.9, 1.0], texture_png: None },
        GlbMaterial {
            name: "ramp concrete".into(),
            base_color: [1.0; 4],
            texture_png: Some(textures::render(Pattern::Checker, [150, 150, 150], [120, 120, 120], 64, &mut trng)),
        },
    ];
    let stage_tris = stage.floor.triangle_count()
        + stage.walls.triangle_count()
        + stage.ceiling.triangle_count()
        + stage.ramp.triangle_count();
    let stage_glb =
        write_glb(&scene, &[(stage.floor, 0), (stage.walls, 1), (stage.ceiling, 2), (stage.ramp, 3)], &stage_mats);
    write_atomic(&out.join("stages").join(format!("{scene}.glb")), &stage_glb)?;
    let stage_cfg = json!({"render_asset": format!("{scene}.glb"), "up": [0, 1, 0], "front": [0, 0, -1], "margin": 0.01, "friction_coefficient": 0.8, "restitution_coefficient": 0.0});
    write_atomic(&out.join("stages").join(format!("{scene}.stage_config.json")), &pretty(&stage_cfg))?;

    // Object templates.
    let mut csv_rows: BTreeMap<String, String> = BTreeMap::new();
    let csv_path = out.join("semantics").join("objects.csv");
    if let Ok(existing) = std::fs::read_to_string(&csv_path) {
        for line in existing.lines().skip(1).filter(|l| !l.is_empty()) {
            if let Some((id, _)) = line.split_once(',') {
                csv_rows.insert(id.to_string(), line.to_string());
            }
        }
    }
    let mut instances = Vec::new();
    let mut written = std::collections::BTreeSet::new();
    for p in &placed {
        let dir = out.join("objects").join(&p.id[..1]);
        if written.insert(p.id.clone()) {
            write_atomic(
                &dir.join(format!("{}.glb", p.id)),
                &write_glb(&p.id, &p.template.parts, &p.template.materials),
            )?;
            let mut cfg = json!({"render_asset": format!("{}.glb", p.id), "up": [0, 1, 0], "front": [0, 0, -1]});
            let sid = p.template.kind.semantic_id();
            if sid != 0 {
                cfg["semantic_id"] = json!(sid);
            }
            write_atomic(&dir.join(format!("{}.object_config.json", p.id)), &pretty(&cfg))?;
            let k = p.template.kind;
            csv_rows.insert(
                p.id.clone(),
                [p.id.as_str(), &csv_field(&p.template.name), k.synset(), k.synset(), k.category(), k.super_category()]
                    .join(","),
            );
        }
        let q = Quat::from_rotation_y(p.yaw);
        instances.push(json!({
            "template_name": p.id,
            "translation": p.translation.to_array().map(|v| (v * 1e5).round() / 1e5),
            "rotation": quat_to_scene_instance(q).map(|v| (v * 1e7).round() / 1e7),
            "non_uniform_scale": [1.0, 1.0, 1.0],
            "motion_type": "STATIC",
        }));
    }
    heldout::write_heldout(out, &placed.iter().map(|p| (p.id.as_str(), &p.template)).collect::<Vec<_>>())?;
    let mut csv = String::from("id,name,wnsynsetkey,main_wnsynsetkey,main_category,super_category\n");
    for line in csv_rows.values() {
        csv.push_str(line);
        csv.push('\n');
    }
    write_atomic(&csv_path, csv.as_bytes())?;

    let mut classes = vec![json!({"name": "unknown", "id": 0})];
    classes.extend(furniture::LEXICON.iter().enumerate().map(|(i, n)| json!({"name": n, "id": i + 1})));
    write_atomic(&out.join("semantics").join("modnav_semantic_lexicon.json"), &pretty(&json!({"classes": classes})))?;
    let regions: Vec<Value> = rooms
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let y = r.level as f32 * STOREY;
            json!({"name": format!("room_{i}"), "label": r.label, "poly_loop": [[r.x0, y, r.z0], [r.x1, y, r.z0], [r.x1, y, r.z1], [r.x0, y, r.z1]],
                   "floor_height": y, "extrusion_height": CEILING, "min_bounds": [r.x0, y, r.z0], "max_bounds": [r.x1, y + CEILING, r.z1]})
        })
        .collect();
    write_atomic(
        &out.join("semantics").join("scenes").join(format!("{scene}.semantic_config.json")),
        &pretty(
            &json!({"semantic_descriptor_filename": "../modnav_semantic_lexicon.json", "region_annotations": regions}),
        ),
    )?;
    let si = json!({
        "stage_instance": {"template_name": format!("stages/{scene}")},
        "translation_origin": "asset_local",
        "object_instances": instances,
        "default_lighting": "",
    });
    let si_path = out.join("scenes").join(format!("{scene}.scene_instance.json"));
    write_atomic(&si_path, &pretty(&si))?;
    let ds = json!({
        "stages": {"paths": {".json": ["stages"]}},
        "objects": {"paths": {".json": ["objects/*"]}},
        "scene_instances": {"default_attributes": {"default_lighting": "", "semantic_scene_instance": "%%CONFIG_NAME_AS_ASSET_FILENAME%%.semantic_config.json"}, "paths": {".json": ["scenes"]}},
        "semantic_scene_descriptor_instances": {"paths": {".json": ["semantics/scenes/*"]}},
    });
    let ds_path = out.join(DATASET_CONFIG);
    write_atomic(&ds_path, &pretty(&ds))?;
    Ok(GenReport {
        scene,
        scene_instance: si_path,
        dataset_config: ds_path,
        objects: placed.len(),
        stage_triangles: stage_tris,
    })
}
