//! A uniform grid over the plane that maps each cell to a list of item ids,
//! stored compactly (one offsets array, one items array).
//!
//! Used for the rail points (each in one cell) and for the running-line
//! samples (each in every cell within its reach), so a lookup touches a few
//! cells instead of scanning every item.

use glam::DVec2;

/// A uniform grid of square cells.
#[derive(Debug, Clone)]
pub struct UniformGrid {
    origin: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// `offsets[c]..offsets[c + 1]` indexes `items` for cell `c`.
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl UniformGrid {
    /// Builds a grid covering `[min, max]` with cells of side `cell` (m);
    /// each `(id, centre, radius)` is listed in every cell its disk's
    /// bounding box touches.
    pub fn build(min: DVec2, max: DVec2, cell: f64, entries: &[(u32, DVec2, f64)]) -> Self {
        let nx = (((max.x - min.x) / cell).ceil() as usize).max(1);
        let ny = (((max.y - min.y) / cell).ceil() as usize).max(1);
        let mut grid = Self {
            origin: min,
            cell,
            nx,
            ny,
            offsets: vec![0; nx * ny + 1],
            items: Vec::new(),
        };
        let mut counts = vec![0u32; nx * ny];
        for &(_, c, r) in entries {
            grid.for_cells(c, r, |i| counts[i] += 1);
        }
        for (i, count) in counts.iter().enumerate() {
            grid.offsets[i + 1] = grid.offsets[i] + count;
        }
        grid.items = vec![0; grid.offsets[nx * ny] as usize];
        let mut fill = grid.offsets.clone();
        for &(id, c, r) in entries {
            let (origin, size, nx, ny) = (grid.origin, grid.cell, grid.nx, grid.ny);
            let items = &mut grid.items;
            cells_of(origin, size, nx, ny, c, r, |i| {
                items[fill[i] as usize] = id;
                fill[i] += 1;
            });
        }
        grid
    }

    fn for_cells(&self, c: DVec2, r: f64, f: impl FnMut(usize)) {
        cells_of(self.origin, self.cell, self.nx, self.ny, c, r, f);
    }

    /// Ids listed in the cell containing `p` (empty outside the grid).
    pub fn cell_items(&self, p: DVec2) -> &[u32] {
        let q = (p - self.origin) / self.cell;
        if q.x < 0.0 || q.y < 0.0 || q.x >= self.nx as f64 || q.y >= self.ny as f64 {
            return &[];
        }
        let i = q.y as usize * self.nx + q.x as usize;
        &self.items[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Calls `f` with every id listed in a cell that the square of
    /// half-side `r` around `p` touches (an id may come more than once when
    /// it was inserted with a radius).
    pub fn visit(&self, p: DVec2, r: f64, mut f: impl FnMut(u32)) {
        self.for_cells(p, r, |i| {
            for &id in &self.items[self.offsets[i] as usize..self.offsets[i + 1] as usize] {
                f(id);
            }
        });
    }
}

fn cells_of(origin: DVec2, cell: f64, nx: usize, ny: usize, c: DVec2, r: f64, mut f: impl FnMut(usize)) {
    let lo = ((c - r - origin) / cell).floor();
    let hi = ((c + r - origin) / cell).floor();
    let clamp = |v: f64, n: usize| v.clamp(0.0, n as f64 - 1.0) as usize;
    if hi.x < 0.0 || hi.y < 0.0 || lo.x >= nx as f64 || lo.y >= ny as f64 {
        return;
    }
    for y in clamp(lo.y, ny)..=clamp(hi.y, ny) {
        for x in clamp(lo.x, nx)..=clamp(hi.x, nx) {
            f(y * nx + x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_land_in_their_cell_and_visits_find_neighbours() {
        let pts = [
            (0u32, DVec2::new(0.5, 0.5), 0.0),
            (1, DVec2::new(3.5, 0.5), 0.0),
            (2, DVec2::new(9.9, 9.9), 0.0),
        ];
        let g = UniformGrid::build(DVec2::ZERO, DVec2::splat(10.0), 1.0, &pts);
        assert_eq!(g.cell_items(DVec2::new(0.1, 0.9)), &[0]);
        assert_eq!(g.cell_items(DVec2::new(9.5, 9.5)), &[2]);
        assert!(g.cell_items(DVec2::new(-1.0, 0.0)).is_empty());
        let mut seen = Vec::new();
        g.visit(DVec2::new(2.0, 0.5), 1.6, |id| seen.push(id));
        seen.sort_unstable();
        assert_eq!(seen, vec![0, 1]);
    }
}
