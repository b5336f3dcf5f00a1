//! Grid specifications and raster layers in the episodic map frame (x forward, y left).
//!
//! A [`GridSpec`] maps a metric point to a cell `(ix, iy)` — `ix` along +x, `iy` along +y — with
//! an explicit rounding rule ([`Centring`]); points outside the grid give `None` and are counted by
//! the callers, never wrapped.

use serde::{Deserialize, Serialize};

/// Where cell centres sit relative to the metric lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Centring {
    /// Cell `i` spans `[(i − o)·s, (i − o + 1)·s)`: index = `floor(x/s) + o`, centre at `(i − o + 0.5)·s`.
    Corner,
    /// Cell `i` is centred on the lattice point `(i − o)·s`: index = `round(x/s) + o` (IMPRINT's 1 m
    /// cells centred on integer metres; ties round away from zero).
    Lattice,
}

/// A cell index: `ix` along x (forward), `iy` along y (left).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    /// Index along x.
    pub ix: i32,
    /// Index along y.
    pub iy: i32,
}

/// A square-cell grid anchored at the episode origin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Cell size in metres.
    pub cell_m: f32,
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// Cell index of the origin along x.
    pub origin_x: i32,
    /// Cell index of the origin along y.
    pub origin_y: i32,
    /// Rounding rule.
    pub centring: Centring,
}

impl GridSpec {
    /// A `size_m × size_m` grid of `cell_m` cells with the origin in the middle.
    pub fn centred(cell_m: f32, size_m: f32, centring: Centring) -> Self {
        let n = (size_m / cell_m).round() as u32;
        Self { cell_m, width: n, height: n, origin_x: (n / 2) as i32, origin_y: (n / 2) as i32, centring }
    }

    /// The cell holding metric point `(x, y)`, or `None` outside the grid (or non-finite input).
    pub fn cell_of(&self, x: f32, y: f32) -> Option<Cell> {
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let f = |v: f32| match self.centring {
            Centring::Corner => modnav_core::vector::floor(v / self.cell_m),
            Centring::Lattice => (v / self.cell_m).round(),
        };
        let (ix, iy) = (f(x) + self.origin_x as f32, f(y) + self.origin_y as f32);
        let c = Cell { ix: ix as i32, iy: iy as i32 };
        self.contains(c).then_some(c)
    }

    /// Whether `c` lies inside the grid.
    pub fn contains(&self, c: Cell) -> bool {
        c.ix >= 0 && c.iy >= 0 && (c.ix as u32) < self.width && (c.iy as u32) < self.height
    }

    /// Metric centre of cell `c`.
    pub fn center(&self, c: Cell) -> (f32, f32) {
        let off = match self.centring {
            Centring::Corner => 0.5,
            Centring::Lattice => 0.0,
        };
        (((c.ix - self.origin_x) as f32 + off) * self.cell_m, ((c.iy - self.origin_y) as f32 + off) * self.cell_m)
    }

    /// Linear index of an in-grid cell.
    pub fn index(&self, c: Cell) -> usize {
        c.iy as usize * self.width as usize + c.ix as usize
    }

    /// The cell of a linear index.
    pub fn cell_at(&self, i: usize) -> Cell {
        Cell { ix: (i % self.width as usize) as i32, iy: (i / self.width as usize) as i32 }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Whether the grid has no cell.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A dense raster layer over a [`GridSpec`].
#[derive(Debug, Clone, PartialEq)]
pub struct Raster<T> {
    /// The grid.
    pub spec: GridSpec,
    /// One value per cell, `iy`-major (row = `iy`).
    pub data: Vec<T>,
}

/// A boolean layer.
pub type BitGrid = Raster<bool>;
/// A float layer.
pub type F32Grid = Raster<f32>;

impl<T: Clone + Default> Raster<T> {
    /// A layer filled with the default value.
    pub fn new(spec: GridSpec) -> Self {
        Self { spec, data: vec![T::default(); spec.len()] }
    }
}

impl<T: Copy> Raster<T> {
    /// The value at `c`, `None` outside.
    pub fn get(&self, c: Cell) -> Option<T> {
        self.spec.contains(c).then(|| self.data[self.spec.index(c)])
    }

    /// Sets the value at `c`; returns false (and does nothing) outside.
    pub fn set(&mut self, c: Cell, v: T) -> bool {
        if self.spec.contains(c) {
            let i = self.spec.index(c);
            self.data[i] = v;
            true
        } else {
            false
        }
    }

    /// Bytes of cell data.
    pub fn bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<T>()
    }
}

impl BitGrid {
    /// Number of set cells.
    pub fn count(&self) -> usize {
        self.data.iter().filter(|b| **b).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_and_lattice_rounding() {
        let g = GridSpec::centred(0.05, 50.0, Centring::Corner);
        assert_eq!((g.width, g.origin_x), (1000, 500));
        assert_eq!(g.cell_of(0.0, 0.0), Some(Cell { ix: 500, iy: 500 }));
        assert_eq!(g.cell_of(0.049, -0.001), Some(Cell { ix: 500, iy: 499 }));
        assert_eq!(g.center(Cell { ix: 500, iy: 499 }), (0.025, -0.025));
        assert_eq!(g.cell_of(25.0, 0.0), None);
        assert_eq!(g.cell_of(-25.0, 0.0), Some(Cell { ix: 0, iy: 500 }));
        assert_eq!(g.cell_of(-25.01, 0.0), None);
        assert_eq!(g.cell_of(f32::NAN, 0.0), None);
        let l = GridSpec::centred(1.0, 50.0, Centring::Lattice);
        assert_eq!(l.cell_of(0.49, -0.51), Some(Cell { ix: 25, iy: 24 }));
        assert_eq!(l.center(Cell { ix: 27, iy: 24 }), (2.0, -1.0));
    }
}
