//! Procedural textures (checker, planks, stripes, speckle), encoded as PNG deterministically.

use modnav_core::Rng;

/// A texture pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pattern {
    /// Two-colour checker board.
    Checker,
    /// Wooden planks with grain.
    Planks,
    /// Horizontal stripes.
    Stripes,
    /// Speckled noise (fabric, plaster).
    Speckle,
}

fn mix(a: [u8; 3], b: [u8; 3], t: f32) -> [u8; 3] {
    [0, 1, 2].map(|i| (a[i] as f32 + (b[i] as f32 - a[i] as f32) * t.clamp(0.0, 1.0)).round() as u8)
}

/// Renders a `size×size` RGB texture of `pattern` between colours `a` and `b`.
pub fn render(pattern: Pattern, a: [u8; 3], b: [u8; 3], size: u32, rng: &mut Rng) -> Vec<u8> {
    let mut px = Vec::with_capacity((size * size * 3) as usize);
    let noise: Vec<f32> = (0..size * size).map(|_| rng.f32()).collect();
    for y in 0..size {
        for x in 0..size {
            let n = noise[(y * size + x) as usize];
            let c = match pattern {
                Pattern::Checker => {
                    if ((x * 4 / size) + (y * 4 / size)).is_multiple_of(2) {
                        a
                    } else {
                        b
                    }
                }
                Pattern::Planks => {
                    let plank = y * 4 / size;
                    let grain = ((x as f32 * 0.35 + plank as f32 * 7.0).sin() * 0.5 + 0.5) * 0.6 + n * 0.4;
                    let edge = (y % (size / 4)) == 0;
                    if edge {
                        mix(b, [0, 0, 0], 0.4)
                    } else {
                        mix(a, b, grain)
                    }
                }
                Pattern::Stripes => {
                    if (y * 8 / size).is_multiple_of(2) {
                        a
                    } else {
                        b
                    }
                }
                Pattern::Speckle => mix(a, b, n * n),
            };
            px.extend_from_slice(&c);
        }
    }
    modnav_core::image::encode_png_rgb(&px, size, size)
}
