//! Parametric furniture and small objects. Each template is built in its asset frame: standing on
//! y = 0, centred in x/z, its front facing −Z (Habitat's convention).

use super::geometry::MeshBuilder;
use super::glb_writer::GlbMaterial;
use super::textures::{self, Pattern};
use glam::Vec3;
use modnav_core::Rng;

/// A furniture kind the generator can place.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// Dining or coffee table.
    Table,
    /// Chair.
    Chair,
    /// Sofa.
    Couch,
    /// Bed.
    Bed,
    /// Bookshelf.
    Shelves,
    /// Plant in a pot.
    PottedPlant,
    /// Lamp.
    TableLamp,
    /// Flat rug (navigable).
    Rug,
    /// Chest of drawers.
    ChestOfDrawers,
    /// Fridge.
    Fridge,
    /// Small: alarm clock.
    AlarmClock,
    /// Small: vase.
    Vase,
    /// Small: bottle.
    Bottle,
    /// Small: bowl.
    Bowl,
    /// Small: book.
    Book,
    /// Small: mug.
    Drinkware,
    /// Small: laptop.
    Laptop,
}

/// The HSSD 28-class lexicon (habitat-formats.md §1.6), ids 1..28; 0 is `unknown`.
pub const LEXICON: [&str; 28] = [
    "alarm_clock",
    "bed",
    "book",
    "bottle",
    "bowl",
    "chair",
    "chest_of_drawers",
    "couch",
    "cushion",
    "drinkware",
    "fridge",
    "laptop",
    "microwave",
    "picture",
    "plate",
    "potted_plant",
    "shelves",
    "shoes",
    "sink",
    "stool",
    "table",
    "table_lamp",
    "toaster",
    "toilet",
    "trashcan",
    "tv",
    "vase",
    "washer_dryer",
];

impl Kind {
    /// Main category (lexicon-style name; `rug` is not in the lexicon).
    pub fn category(self) -> &'static str {
        match self {
            Kind::Table => "table",
            Kind::Chair => "chair",
            Kind::Couch => "couch",
            Kind::Bed => "bed",
            Kind::Shelves => "shelves",
            Kind::PottedPlant => "potted_plant",
            Kind::TableLamp => "table_lamp",
            Kind::Rug => "rug",
            Kind::ChestOfDrawers => "chest_of_drawers",
            Kind::Fridge => "fridge",
            Kind::AlarmClock => "alarm_clock",
            Kind::Vase => "vase",
            Kind::Bottle => "bottle",
            Kind::Bowl => "bowl",
            Kind::Book => "book",
            Kind::Drinkware => "drinkware",
            Kind::Laptop => "laptop",
        }
    }

    /// Lexicon class id (0 when the category is not one of the 28 classes).
    pub fn semantic_id(self) -> u32 {
        LEXICON.iter().position(|c| *c == self.category()).map(|i| i as u32 + 1).unwrap_or(0)
    }

    /// WordNet synset key in HSSD's style.
    pub fn synset(self) -> &'static str {
        match self {
            Kind::Table => "table.n.02",
            Kind::Chair => "chair.n.01",
            Kind::Couch => "sofa.n.01",
            Kind::Bed => "bed.n.01",
            Kind::Shelves => "bookshelf.n.01",
            Kind::PottedPlant => "pot_plant.n.01",
            Kind::TableLamp => "table_lamp.n.01",
            Kind::Rug => "rug.n.01",
            Kind::ChestOfDrawers => "chest_of_drawers.n.01",
            Kind::Fridge => "electric_refrigerator.n.01",
            Kind::AlarmClock => "alarm_clock.n.01",
            Kind::Vase => "vase.n.01",
            Kind::Bottle => "bottle.n.01",
            Kind::Bowl => "bowl.n.03",
            Kind::Book => "book.n.01",
            Kind::Drinkware => "mug.n.04",
            Kind::Laptop => "laptop.n.01",
        }
    }

    /// HSSD-style super category.
    pub fn super_category(self) -> &'static str {
        if self.is_small() {
            "small_object"
        } else {
            "furniture"
        }
    }

    /// Whether this is a small object placed on a surface.
    pub fn is_small(self) -> bool {
        matches!(
            self,
            Kind::AlarmClock | Kind::Vase | Kind::Bottle | Kind::Bowl | Kind::Book | Kind::Drinkware | Kind::Laptop
        )
    }

    /// Whether small objects can stand on it, and at which height.
    pub fn surface_height(self, size: Vec3) -> Option<f32> {
        match self {
            Kind::Table | Kind::ChestOfDrawers => Some(size.y),
            Kind::Shelves => Some(size.y),
            _ => None,
        }
    }
}

const COLOURS: [(&str, [u8; 3]); 10] = [
    ("grey", [128, 128, 132]),
    ("navy blue", [36, 52, 110]),
    ("mustard yellow", [204, 160, 40]),
    ("forest green", [40, 100, 60]),
    ("brick red", [160, 50, 40]),
    ("cream", [236, 226, 200]),
    ("charcoal", [54, 54, 58]),
    ("teal", [30, 128, 128]),
    ("burnt orange", [200, 96, 32]),
    ("white", [240, 240, 240]),
];
const WOODS: [(&str, [u8; 3]); 4] =
    [("oak", [176, 132, 84]), ("walnut", [110, 72, 44]), ("pine", [214, 180, 130]), ("white-painted", [230, 230, 226])];

fn linear(c: [u8; 3]) -> [f32; 4] {
    let f = |v: u8| {
        let s = v as f32 / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c[0]), f(c[1]), f(c[2]), 1.0]
}

/// A built template: descriptive name, size, parts and materials.
pub struct Template {
    /// Kind.
    pub kind: Kind,
    /// Variant number (same kind + variant = same template).
    pub variant: u32,
    /// Long-tail name, e.g. "Couch: navy blue three-seat fabric sofa with oak legs".
    pub name: String,
    /// Extent (x width, y height, z depth).
    pub size: Vec3,
    /// Mesh parts with material indices.
    pub parts: Vec<(MeshBuilder, usize)>,
    /// Materials.
    pub materials: Vec<GlbMaterial>,
}

/// Builds template `variant` of `kind`; the same arguments always give the same template.
pub fn build(kind: Kind, variant: u32) -> Template {
    build_from(kind, variant, Rng::stream(variant as u64, kind.category()), None)
}

/// The colour or wood of `table` whose name occurs in `description` (the longest such name).
fn named_in<const N: usize>(
    table: &[(&'static str, [u8; 3]); N],
    description: &str,
) -> Option<(&'static str, [u8; 3])> {
    let d = description.to_ascii_lowercase();
    table.iter().filter(|(n, _)| d.contains(n)).max_by_key(|(n, _)| n.len()).copied()
}

/// Held-out model `k` for a long-tail `description` of `kind`: a model that *fits the
/// description* — its colour and wood are the ones the description names (each channel jittered
/// by up to ±14), its fabric pattern drawn at random — with shape and proportions drawn from its
/// own seed stream (`heldout/<description>`, `k`), so it is never the template the description
/// came from. The generator writes these as the offline retrieval catalogue (placed in no scene).
pub fn build_heldout(kind: Kind, description: &str, k: u32) -> Template {
    let mut t =
        build_from(kind, 1_000_000 + k, Rng::stream(k as u64, &format!("heldout/{description}")), Some(description));
    // Proportions: a non-uniform scale of 0.8–1.25 per axis (about the asset origin: the model
    // still stands on y = 0, centred), so kinds whose shape has no random parameters (the small
    // objects) differ from their template too. Normals follow the inverse transpose.
    let mut rng = Rng::stream(k as u64, &format!("heldout-scale/{description}"));
    let s = Vec3::new(rng.range(0.8, 1.25), rng.range(0.8, 1.25), rng.range(0.8, 1.25));
    for (m, _) in &mut t.parts {
        m.positions.iter_mut().for_each(|p| *p *= s);
        m.normals.iter_mut().for_each(|n| *n = (*n / s).normalize_or_zero());
    }
    t.size *= s;
    t
}

fn build_from(kind: Kind, variant: u32, mut rng: Rng, like: Option<&str>) -> Template {
    let (mut cname, mut colour) = *rng.pick(&COLOURS);
    let (mut wname, mut wood) = *rng.pick(&WOODS);
    let mut pattern = Pattern::Speckle;
    if let Some(d) = like {
        let jitter = |c: [u8; 3], rng: &mut Rng| c.map(|v| (v as f32 + rng.range(-14.0, 14.0)).clamp(0.0, 255.0) as u8);
        if let Some((n, c)) = named_in(&COLOURS, d) {
            cname = n;
            colour = c;
        }
        if let Some((n, c)) = named_in(&WOODS, d) {
            wname = n;
            wood = c;
        }
        colour = jitter(colour, &mut rng);
        wood = jitter(wood, &mut rng);
        pattern = *rng.pick(&[Pattern::Speckle, Pattern::Stripes, Pattern::Checker]);
    }
    let fabric = GlbMaterial {
        name: format!("{cname} fabric"),
        base_color: [1.0; 4],
        texture_png: Some(textures::render(
            pattern,
            colour,
            [colour[0] / 2, colour[1] / 2, colour[2] / 2],
            32,
            &mut rng,
        )),
    };
    let woodm = GlbMaterial {
        name: format!("{wname} wood"),
        base_color: [1.0; 4],
        texture_png: Some(textures::render(
            Pattern::Planks,
            wood,
            [wood[0] / 2, wood[1] / 2, wood[2] / 2],
            32,
            &mut rng,
        )),
    };
    let plain = |n: &str, c: [u8; 3]| GlbMaterial { name: n.to_string(), base_color: linear(c), texture_png: None };
    let mut a = MeshBuilder::default();
    let mut b = MeshBuilder::default();
    let legs = |m: &mut MeshBuilder, w: f32, d: f32, h: f32, t: f32| {
        for (sx, sz) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            let c = Vec3::new(sx * (w / 2.0 - t), 0.0, sz * (d / 2.0 - t));
            m.aabox(c - Vec3::new(t / 2.0, 0.0, t / 2.0), c + Vec3::new(t / 2.0, h, t / 2.0), 1);
        }
    };
    let (name, size, materials) = match kind {
        Kind::Table => {
            let (w, d, h) = (rng.range(0.9, 1.6), rng.range(0.6, 0.9), rng.range(0.42, 0.76));
            a.aabox(Vec3::new(-w / 2.0, h - 0.04, -d / 2.0), Vec3::new(w / 2.0, h, d / 2.0), 1);
            legs(&mut a, w, d, h - 0.04, 0.05);
            let shape = if h < 0.55 { "low coffee table" } else { "dining table" };
            (format!("Table: {wname} {shape} with square legs"), Vec3::new(w, h, d), vec![woodm])
        }
        Kind::Chair => {
            let (w, h) = (rng.range(0.42, 0.5), 0.45);
            a.aabox(Vec3::new(-w / 2.0, h - 0.05, -w / 2.0), Vec3::new(w / 2.0, h, w / 2.0), 1);
            legs(&mut a, w, w, h - 0.05, 0.04);
            b.aabox(Vec3::new(-w / 2.0, h, w / 2.0 - 0.05), Vec3::new(w / 2.0, h + 0.45, w / 2.0), 1);
            (
                format!("Chair: {wname} dining chair with a {cname} upholstered back"),
                Vec3::new(w, h + 0.45, w),
                vec![woodm, fabric],
            )
        }
        Kind::Couch => {
            let seats = 2 + rng.below(2) as u32;
            let w = 0.7 * seats as f32 + 0.4;
            let d = 0.9;
            b.aabox(Vec3::new(-w / 2.0, 0.1, -d / 2.0), Vec3::new(w / 2.0, 0.42, d / 2.0), 1);
            b.aabox(Vec3::new(-w / 2.0, 0.42, d / 2.0 - 0.22), Vec3::new(w / 2.0, 0.85, d / 2.0), 1);
            for sx in [-1.0, 1.0] {
                b.aabox(Vec3::new(sx * w / 2.0 - 0.1, 0.42, -d / 2.0), Vec3::new(sx * w / 2.0 + 0.1, 0.62, d / 2.0), 1);
            }
            legs(&mut a, w, d, 0.1, 0.05);
            let n = if seats == 2 { "two-seat" } else { "three-seat" };
            (
                format!("Couch: {cname} {n} fabric sofa with {wname} legs"),
                Vec3::new(w + 0.2, 0.85, d),
                vec![woodm, fabric],
            )
        }
        Kind::Bed => {
            let w = if rng.f32() < 0.5 { 1.0 } else { 1.6 };
            let d = 2.05;
            a.aabox(Vec3::new(-w / 2.0, 0.0, -d / 2.0), Vec3::new(w / 2.0, 0.3, d / 2.0), 1);
            a.aabox(Vec3::new(-w / 2.0, 0.0, d / 2.0 - 0.06), Vec3::new(w / 2.0, 1.0, d / 2.0), 1);
            b.aabox(
                Vec3::new(-w / 2.0 + 0.03, 0.3, -d / 2.0 + 0.03),
                Vec3::new(w / 2.0 - 0.03, 0.5, d / 2.0 - 0.06),
                1,
            );
            b.aabox(Vec3::new(-w / 2.0 + 0.15, 0.5, d / 2.0 - 0.5), Vec3::new(w / 2.0 - 0.15, 0.62, d / 2.0 - 0.1), 1);
            let n = if w < 1.2 { "single" } else { "double" };
            (format!("Bed: {wname} {n} bed with a {cname} duvet"), Vec3::new(w, 1.0, d), vec![woodm, fabric])
        }
        Kind::Shelves => {
            let (w, h, d) = (rng.range(0.6, 1.2), rng.range(1.2, 1.9), 0.35);
            for sx in [-1.0, 1.0] {
                a.aabox(Vec3::new(sx * w / 2.0 - 0.02, 0.0, -d / 2.0), Vec3::new(sx * w / 2.0 + 0.02, h, d / 2.0), 1);
            }
            for k in 0..5 {
                let y = k as f32 * (h - 0.02) / 4.0;
                a.aabox(Vec3::new(-w / 2.0, y, -d / 2.0), Vec3::new(w / 2.0, y + 0.02, d / 2.0), 1);
            }
            a.aabox(Vec3::new(-w / 2.0, 0.0, d / 2.0 - 0.01), Vec3::new(w / 2.0, h, d / 2.0), 1);
            (format!("Shelves: {wname} open bookshelf with five shelves"), Vec3::new(w + 0.04, h, d), vec![woodm])
        }
        Kind::PottedPlant => {
            let r = rng.range(0.15, 0.25);
            let h = rng.range(0.3, 0.45);
            a.cylinder(Vec3::ZERO, r * 0.8, r, h, 16);
            let f = rng.range(0.3, 0.5);
            b.sphere(Vec3::new(0.0, h + f * 0.9, 0.0), Vec3::new(f, f, f), 8, 12);
            let leaves = GlbMaterial {
                name: "leaves".into(),
                base_color: [1.0; 4],
                texture_png: Some(textures::render(Pattern::Speckle, [40, 120, 40], [10, 60, 20], 32, &mut rng)),
            };
            (
                format!("Potted plant: leafy fern in a {cname} ceramic pot"),
                Vec3::new(2.0 * f, h + 1.9 * f, 2.0 * f),
                vec![plain("ceramic", colour), leaves],
            )
        }
        Kind::TableLamp => {
            let h = rng.range(1.2, 1.6);
            a.cylinder(Vec3::ZERO, 0.15, 0.15, 0.03, 16);
            a.cylinder(Vec3::new(0.0, 0.03, 0.0), 0.015, 0.015, h - 0.3, 8);
            b.cylinder(Vec3::new(0.0, h - 0.3, 0.0), 0.22, 0.14, 0.3, 16);
            (
                format!("Table lamp: brass floor lamp with a {cname} drum shade"),
                Vec3::new(0.44, h, 0.44),
                vec![plain("brass", [180, 150, 60]), fabric],
            )
        }
        Kind::Rug => {
            let (w, d) = (rng.range(1.2, 2.0), rng.range(0.8, 1.4));
            a.aabox(Vec3::new(-w / 2.0, 0.0, -d / 2.0), Vec3::new(w / 2.0, 0.01, d / 2.0), 1);
            let m = GlbMaterial {
                name: "rug".into(),
                base_color: [1.0; 4],
                texture_png: Some(textures::render(Pattern::Stripes, colour, [230, 220, 200], 32, &mut rng)),
            };
            (format!("Rug: {cname} and cream striped flat-weave rug"), Vec3::new(w, 0.01, d), vec![m])
        }
        Kind::ChestOfDrawers => {
            let (w, h, d) = (rng.range(0.7, 1.1), rng.range(0.7, 0.95), 0.45);
            a.aabox(Vec3::new(-w / 2.0, 0.0, -d / 2.0 + 0.02), Vec3::new(w / 2.0, h, d / 2.0), 1);
            for k in 0..3 {
                let y0 = 0.05 + k as f32 * (h - 0.1) / 3.0;
                b.aabox(
                    Vec3::new(-w / 2.0 + 0.04, y0 + 0.02, -d / 2.0),
                    Vec3::new(w / 2.0 - 0.04, y0 + (h - 0.1) / 3.0 - 0.02, -d / 2.0 + 0.02),
                    1,
                );
            }
            (
                format!("Chest of drawers: {wname} three-drawer dresser with {cname} fronts"),
                Vec3::new(w, h, d),
                vec![woodm, plain("drawer fronts", colour)],
            )
        }
        Kind::Fridge => {
            let (w, h, d) = (0.7, rng.range(1.7, 1.9), 0.7);
            a.aabox(Vec3::new(-w / 2.0, 0.0, -d / 2.0), Vec3::new(w / 2.0, h, d / 2.0), 1);
            b.aabox(
                Vec3::new(w / 2.0 - 0.1, h * 0.5, -d / 2.0 - 0.04),
                Vec3::new(w / 2.0 - 0.07, h * 0.8, -d / 2.0),
                1,
            );
            (
                format!("Fridge: {cname} retro two-door refrigerator"),
                Vec3::new(w, h, d + 0.04),
                vec![plain("enamel", colour), plain("chrome", [200, 200, 205])],
            )
        }
        Kind::AlarmClock => {
            let r = 0.06;
            a.cylinder(Vec3::new(0.0, 0.0, 0.0), r, r, 0.05, 16);
            a.aabox(Vec3::new(-r, 0.0, -0.03), Vec3::new(r, 2.0 * r, 0.03), 1);
            for sx in [-1.0, 1.0] {
                b.sphere(Vec3::new(sx * r * 0.6, 2.0 * r + 0.02, 0.0), Vec3::splat(0.03), 4, 8);
            }
            (
                format!("Alarm clock: {cname} twin-bell mechanical alarm clock"),
                Vec3::new(2.0 * r, 2.0 * r + 0.05, 2.0 * r),
                vec![plain("clock body", colour), plain("bells", [200, 190, 80])],
            )
        }
        Kind::Vase => {
            let h = rng.range(0.2, 0.4);
            a.cylinder(Vec3::ZERO, 0.06, 0.09, h, 16);
            (format!("Vase: tall {cname} glazed ceramic vase"), Vec3::new(0.18, h, 0.18), vec![plain("glaze", colour)])
        }
        Kind::Bottle => {
            a.cylinder(Vec3::ZERO, 0.04, 0.04, 0.2, 12);
            a.cylinder(Vec3::new(0.0, 0.2, 0.0), 0.04, 0.015, 0.08, 12);
            (
                format!("Bottle: {cname} glass wine bottle with a cork"),
                Vec3::new(0.08, 0.28, 0.08),
                vec![plain("glass", colour)],
            )
        }
        Kind::Bowl => {
            a.cylinder(Vec3::ZERO, 0.06, 0.12, 0.07, 16);
            (
                format!("Bowl: {cname} stoneware fruit bowl"),
                Vec3::new(0.24, 0.07, 0.24),
                vec![plain("stoneware", colour)],
            )
        }
        Kind::Book => {
            a.aabox(Vec3::new(-0.1, 0.0, -0.14), Vec3::new(0.1, 0.04, 0.14), 1);
            (format!("Book: {cname} hardcover atlas"), Vec3::new(0.2, 0.04, 0.28), vec![plain("cover", colour)])
        }
        Kind::Drinkware => {
            a.cylinder(Vec3::ZERO, 0.045, 0.045, 0.1, 16);
            b.aabox(Vec3::new(0.045, 0.02, -0.01), Vec3::new(0.075, 0.08, 0.01), 1);
            (
                format!("Drinkware: {cname} enamel camping mug"),
                Vec3::new(0.12, 0.1, 0.09),
                vec![plain("enamel", colour), plain("handle", colour)],
            )
        }
        Kind::Laptop => {
            a.aabox(Vec3::new(-0.17, 0.0, -0.12), Vec3::new(0.17, 0.02, 0.12), 1);
            b.aabox(Vec3::new(-0.17, 0.02, 0.1), Vec3::new(0.17, 0.24, 0.12), 1);
            (
                format!("Laptop: {cname} 14-inch laptop, lid open"),
                Vec3::new(0.34, 0.24, 0.24),
                vec![plain("aluminium", [190, 190, 195]), plain("lid", colour)],
            )
        }
    };
    let nmat = materials.len();
    let mut parts = vec![(a, 0)];
    if !b.indices.is_empty() {
        parts.push((b, 1.min(nmat - 1)));
    }
    Template { kind, variant, name, size, parts, materials }
}
