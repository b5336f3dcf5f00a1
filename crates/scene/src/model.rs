//! The in-memory scene every loader produces, in the Habitat world frame (Y up, −Z forward, metres).

use glam::{Mat4, Vec2, Vec3};
use serde::Serialize;
use std::path::PathBuf;

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Aabb {
    /// Minimum corner.
    pub min: Vec3,
    /// Maximum corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (grows from nothing).
    pub const EMPTY: Aabb = Aabb { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    /// The box around `points` (empty when there are none).
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Self {
        let mut b = Self::EMPTY;
        for p in points {
            b.grow(p);
        }
        b
    }

    /// Grows the box to hold `p`.
    pub fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// The union of two boxes.
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    /// Whether the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x
    }

    /// Centre of the box.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The box around this one's eight corners after `m`.
    pub fn transformed(&self, m: &Mat4) -> Aabb {
        if self.is_empty() {
            return *self;
        }
        Aabb::from_points((0..8).map(|i| {
            let c = Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            );
            m.transform_point3(c)
        }))
    }
}

/// Who a mesh belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Owner {
    /// The stage (walls, floors, ceilings): semantic instance id 0.
    Stage,
    /// The object instance at this index of [`Scene::objects`].
    Object(usize),
}

/// A triangle mesh in world coordinates.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// Name (glTF node/mesh name or OBJ model name).
    pub name: String,
    /// Vertex positions, metres, world frame.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, world frame (same length as `positions`).
    pub normals: Vec<Vec3>,
    /// Texture coordinates (same length as `positions`; zeros when the asset has none).
    pub uvs: Vec<Vec2>,
    /// Counter-clockwise triangles (front faces).
    pub triangles: Vec<[u32; 3]>,
    /// Index into [`Scene::materials`].
    pub material: usize,
}

/// A material: base colour factor (linear RGBA) times an optional sRGB texture.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Material {
    /// Name from the asset.
    pub name: String,
    /// Linear RGBA base colour factor.
    pub base_color: [f32; 4],
    /// Index into [`Scene::textures`].
    pub base_color_texture: Option<usize>,
    /// Whether back faces are drawn too.
    pub double_sided: bool,
}

impl Default for Material {
    fn default() -> Self {
        Self { name: "default".into(), base_color: [0.8, 0.8, 0.8, 1.0], base_color_texture: None, double_sided: false }
    }
}

/// An RGBA8 texture as stored (sRGB-encoded colour).
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Name or source path.
    pub name: String,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// RGBA8 texels, row by row from the top.
    pub rgba8: Vec<u8>,
}

/// How an instance's `translation` is interpreted (habitat-sim's `translation_origin`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TranslationOrigin {
    /// `translation` places the asset's own origin (HSSD, and habitat-sim's default).
    AssetLocal,
    /// `translation` places the asset's centre of mass / bounding-box centre.
    Com,
}

/// How an object may move (habitat-sim's `motion_type`); the navmesh includes STATIC ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MotionType {
    /// Never moves.
    Static,
    /// Moved by code only.
    Kinematic,
    /// Simulated.
    Dynamic,
}

/// One placed object.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectInstance {
    /// Instance id, 1, 2, … in instancing order (habitat-sim's rigid object ids; the stage is 0).
    /// The semantic sensor reports this id.
    pub id: u32,
    /// The scene instance's `template_name`.
    pub template: String,
    /// Main category (HSSD `objects.csv` `main_category`, else the lexicon class of `semantic_id`).
    pub category: String,
    /// Long-tail descriptive name (HSSD `objects.csv` `name`), else the template name.
    pub name: String,
    /// Class id from the object config's `semantic_id` (an index into the lexicon; 0 = unknown).
    pub semantic_id: u32,
    /// Asset → world transform.
    pub transform: Mat4,
    /// World-space bounding box of the object's geometry.
    pub aabb: Aabb,
    /// Motion type.
    pub motion_type: MotionType,
}

/// A labelled region (HSSD `semantic_config` `region_annotations`).
#[derive(Debug, Clone, Serialize)]
pub struct Region {
    /// Region name.
    pub name: String,
    /// Room label, e.g. `bedroom`.
    pub label: String,
    /// Floor outline, world coordinates.
    pub poly_loop: Vec<Vec3>,
    /// Floor height, metres.
    pub floor_height: f32,
    /// Height of the extruded outline.
    pub extrusion_height: f32,
}

/// A loaded scene: meshes in world coordinates, attributed to the stage or to object instances.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// Where it was loaded from.
    pub source: PathBuf,
    /// Triangle meshes, world frame.
    pub meshes: Vec<Mesh>,
    /// Which stage/object each mesh belongs to (parallel to `meshes`).
    pub owners: Vec<Owner>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Textures.
    pub textures: Vec<Texture>,
    /// Object instances.
    pub objects: Vec<ObjectInstance>,
    /// The stage template name (empty for a plain GLB/OBJ).
    pub stage_template: String,
    /// Region annotations.
    pub regions: Vec<Region>,
    /// Lexicon classes by id (`id → name`).
    pub lexicon: Vec<(u32, String)>,
    /// Warnings raised while loading (also logged).
    pub warnings: Vec<String>,
}

impl Scene {
    /// Total triangle count.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }

    /// Total vertex count.
    pub fn vertex_count(&self) -> usize {
        self.meshes.iter().map(|m| m.positions.len()).sum()
    }

    /// Bounds of all geometry.
    pub fn bounds(&self) -> Aabb {
        self.meshes.iter().fold(Aabb::EMPTY, |b, m| b.union(&Aabb::from_points(m.positions.iter().copied())))
    }

    /// The triangles a navmesh is built from (habitat-sim's rule): the stage's, plus those of
    /// STATIC objects when `include_static_objects` (HSSD ObjectNav); DYNAMIC and KINEMATIC objects
    /// never count. Meshes in scene order, vertices in their order.
    pub fn collision_triangles(&self, include_static_objects: bool) -> modnav_core::TriangleSoup {
        let mut soup = modnav_core::TriangleSoup::default();
        for (mesh, owner) in self.meshes.iter().zip(&self.owners) {
            let keep = match owner {
                Owner::Stage => true,
                Owner::Object(i) => include_static_objects && self.objects[*i].motion_type == MotionType::Static,
            };
            if keep {
                soup.extend(&mesh.positions, &mesh.triangles);
            }
        }
        soup
    }

    /// Every triangle of the scene (stage and all objects), e.g. for pictures.
    pub fn triangles(&self) -> modnav_core::TriangleSoup {
        let mut soup = modnav_core::TriangleSoup::default();
        for mesh in &self.meshes {
            soup.extend(&mesh.positions, &mesh.triangles);
        }
        soup
    }

    /// Records a warning and logs it.
    pub fn warn(&mut self, msg: String) {
        tracing::warn!("{msg}");
        self.warnings.push(msg);
    }

    /// Appends another scene's meshes, materials and textures under `owner`, re-indexing materials.
    pub fn append_meshes(&mut self, asset: &Asset, transform: &Mat4, owner: Owner) {
        let tex_base = self.textures.len();
        self.textures.extend(asset.textures.iter().cloned());
        let mat_base = self.materials.len();
        self.materials.extend(
            asset
                .materials
                .iter()
                .map(|m| Material { base_color_texture: m.base_color_texture.map(|t| t + tex_base), ..m.clone() }),
        );
        for mesh in &asset.meshes {
            self.meshes.push(transform_mesh(mesh, transform, mat_base));
            self.owners.push(owner);
        }
    }

    /// Bytes held by geometry and textures (a lower bound on the scene's memory).
    pub fn heap_bytes(&self) -> usize {
        let geo: usize = self
            .meshes
            .iter()
            .map(|m| m.positions.len() * 12 + m.normals.len() * 12 + m.uvs.len() * 8 + m.triangles.len() * 12)
            .sum();
        geo + self.textures.iter().map(|t| t.rgba8.len()).sum::<usize>()
    }
}

/// A loaded asset (one GLB/OBJ) in its own frame, before placement.
#[derive(Debug, Clone, Default)]
pub struct Asset {
    /// Meshes with node transforms applied.
    pub meshes: Vec<Mesh>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Textures.
    pub textures: Vec<Texture>,
    /// Warnings raised while loading.
    pub warnings: Vec<String>,
}

impl Asset {
    /// Bounds of all geometry in the asset frame.
    pub fn bounds(&self) -> Aabb {
        self.meshes.iter().fold(Aabb::EMPTY, |b, m| b.union(&Aabb::from_points(m.positions.iter().copied())))
    }

    /// Bounds after `m`, computed from every vertex (exact, unlike [`Aabb::transformed`]).
    pub fn bounds_after(&self, m: &Mat4) -> Aabb {
        Aabb::from_points(self.meshes.iter().flat_map(|mesh| mesh.positions.iter().map(|p| m.transform_point3(*p))))
    }

    /// Total triangle count.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }

    /// Wraps the asset as a scene whose single owner is the stage.
    pub fn into_scene(self, source: PathBuf) -> Scene {
        let mut scene = Scene { source, warnings: self.warnings.clone(), ..Default::default() };
        scene.append_meshes(&self, &Mat4::IDENTITY, Owner::Stage);
        scene
    }
}

/// Applies `m` to a mesh: positions by `m`, normals by its inverse transpose, winding flipped for
/// mirroring transforms so that front faces stay counter-clockwise.
pub fn transform_mesh(mesh: &Mesh, m: &Mat4, material_base: usize) -> Mesh {
    let n = glam::Mat3::from_mat4(*m).inverse().transpose();
    let mirror = m.determinant() < 0.0;
    Mesh {
        name: mesh.name.clone(),
        positions: mesh.positions.iter().map(|p| m.transform_point3(*p)).collect(),
        normals: mesh.normals.iter().map(|v| (n * *v).normalize_or(Vec3::Y)).collect(),
        uvs: mesh.uvs.clone(),
        triangles: if mirror {
            mesh.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect()
        } else {
            mesh.triangles.clone()
        },
        material: mesh.material + material_base,
    }
}

/// Area-weighted vertex normals for a mesh that has none.
pub fn compute_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let f = (b - a).cross(c - a);
        for &i in t {
            n[i as usize] += f;
        }
    }
    n.into_iter().map(|v| v.normalize_or(Vec3::Y)).collect()
}
