//! Top-down pictures of maps: x (forward) up, y (left) to the left, cropped to where the map has
//! data (plus 1 m). Colours and PNG encoding are `modnav_core`'s (`draw::heat`, `draw::palette`, `encode_png`).

use crate::grid::{BitGrid, Cell, GridSpec};
use modnav_core::Rgb8;

/// A drawing surface over a crop of a grid.
pub struct Canvas {
    spec: GridSpec,
    min: Cell,
    max: Cell,
    scale: u32,
    img: Rgb8,
}

impl Canvas {
    /// A canvas cropped to the set cells of `layers` (the whole grid when they are empty).
    pub fn new(spec: GridSpec, layers: &[&BitGrid]) -> Self {
        let (mut min, mut max) = (Cell { ix: i32::MAX, iy: i32::MAX }, Cell { ix: i32::MIN, iy: i32::MIN });
        for l in layers {
            for (i, _) in l.data.iter().enumerate().filter(|(_, b)| **b) {
                let c = spec.cell_at(i);
                min = Cell { ix: min.ix.min(c.ix), iy: min.iy.min(c.iy) };
                max = Cell { ix: max.ix.max(c.ix), iy: max.iy.max(c.iy) };
            }
        }
        Self::with_crop(spec, min, max)
    }

    /// A canvas over the cells `min..=max` (grown by 1 m and clipped to the grid).
    pub fn with_crop(spec: GridSpec, min: Cell, max: Cell) -> Self {
        let m = (1.0 / spec.cell_m).ceil() as i32;
        let (min, max) = if min.ix > max.ix {
            (Cell { ix: 0, iy: 0 }, Cell { ix: spec.width as i32 - 1, iy: spec.height as i32 - 1 })
        } else {
            (
                Cell { ix: (min.ix - m).max(0), iy: (min.iy - m).max(0) },
                Cell { ix: (max.ix + m).min(spec.width as i32 - 1), iy: (max.iy + m).min(spec.height as i32 - 1) },
            )
        };
        let cells = ((max.ix - min.ix + 1).max(max.iy - min.iy + 1)) as u32;
        let scale = (512 / cells.max(1)).clamp(1, 32);
        let (w, h) = ((max.iy - min.iy + 1) as u32 * scale, (max.ix - min.ix + 1) as u32 * scale);
        Self { spec, min, max, scale, img: Rgb8::filled(w, h, [205, 205, 205]) }
    }

    fn pixel_of(&self, c: Cell) -> Option<(u32, u32)> {
        if c.ix < self.min.ix || c.ix > self.max.ix || c.iy < self.min.iy || c.iy > self.max.iy {
            return None;
        }
        Some(((self.max.iy - c.iy) as u32 * self.scale, (self.max.ix - c.ix) as u32 * self.scale))
    }

    /// Fills one cell.
    pub fn cell(&mut self, c: Cell, rgb: [u8; 3]) {
        if let Some((px, py)) = self.pixel_of(c) {
            for y in py..py + self.scale {
                for x in px..px + self.scale {
                    if let Some(p) = self.img.get_mut(x, y) {
                        *p = rgb;
                    }
                }
            }
        }
    }

    /// Paints every cell of the crop for which `f` gives a colour.
    pub fn paint(&mut self, f: impl Fn(Cell) -> Option<[u8; 3]>) {
        for ix in self.min.ix..=self.max.ix {
            for iy in self.min.iy..=self.max.iy {
                let c = Cell { ix, iy };
                if let Some(rgb) = f(c) {
                    self.cell(c, rgb);
                }
            }
        }
    }

    /// A 5×5-pixel dot at the metric point `xy`.
    pub fn dot(&mut self, xy: (f32, f32), rgb: [u8; 3]) {
        let Some(c) = self.spec.cell_of(xy.0, xy.1) else { return };
        let Some((px, py)) = self.pixel_of(c) else { return };
        let (cx, cy) = ((px + self.scale / 2) as i64, (py + self.scale / 2) as i64);
        for dy in -2..=2 {
            for dx in -2..=2 {
                if let Some(p) = self.img.get_mut((cx + dx).max(0) as u32, (cy + dy).max(0) as u32) {
                    *p = rgb;
                }
            }
        }
    }

    /// A polyline through metric points (cell-sampled).
    pub fn path(&mut self, pts: &[(f32, f32)], rgb: [u8; 3]) {
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = (((b.0 - a.0).hypot(b.1 - a.1) / (self.spec.cell_m * 0.5)).ceil() as usize).max(1);
            for i in 0..=n {
                let t = i as f32 / n as f32;
                if let Some(c) = self.spec.cell_of(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t) {
                    self.cell(c, rgb);
                }
            }
        }
        if let Some(last) = pts.last() {
            self.dot(*last, rgb);
        }
    }

    /// The finished picture.
    pub fn finish(self) -> Rgb8 {
        self.img
    }
}
