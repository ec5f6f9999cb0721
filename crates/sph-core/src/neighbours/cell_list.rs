//! Cell-list build of the CSR neighbour list (Hockney & Eastwood 1988, linked cells), with the
//! cells periodic in x (and in y for a domain periodic in y). Cells are at least as wide as the largest listing radius, so the 3 x 3
//! block of cells around a particle holds all its neighbours.

use super::{within, NeighbourList};
use crate::domain::Domain;
use crate::particles::Particles;

/// Build (or rebuild in place, reusing allocations) the list for rows 0..n_rows.
pub fn build_cell_list(
    list: &mut NeighbourList,
    p: &Particles,
    domain: &Domain,
    n_rows: usize,
    kappa: f64,
    skin: f64,
) {
    let n = p.len();
    list.skin = skin;
    list.kappa = kappa;
    let h_max = p.h.iter().cloned().fold(0.0_f64, f64::max);
    let rc = kappa * h_max + skin;
    let ncx = ((domain.width / rc).floor() as usize).max(1);
    let cell_w = domain.width / ncx as f64;
    // Rows of cells: over the particles' extent between walls (wall rows included), over the
    // period when periodic in y, as wide as the columns are.
    let (y_min, cell_h, ncy) = if domain.periodic_y {
        let ncy = ((domain.gap / rc).floor() as usize).max(1);
        (0.0, domain.gap / ncy as f64, ncy)
    } else {
        let (mut y_min, mut y_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for &y in &p.y {
            if y.is_finite() {
                y_min = y_min.min(y);
                y_max = y_max.max(y);
            }
        }
        if !y_min.is_finite() {
            y_min = 0.0;
            y_max = 0.0;
        }
        (y_min, rc, (((y_max - y_min) / rc).floor() as usize) + 1)
    };
    let cell_of = |i: usize| -> (usize, usize) {
        // Saturating float-to-int casts: NaN and out-of-range coordinates land in an edge cell
        // instead of panicking; the run's own checks report them.
        let cx = ((domain.wrap_x(p.x[i]) / cell_w) as usize).min(ncx - 1);
        let cy = (((domain.wrap_y(p.y[i]) - y_min) / cell_h) as usize).min(ncy - 1);
        (cx, cy)
    };
    // Counting sort of particles into cells.
    let n_cells = ncx * ncy;
    let mut start = vec![0u32; n_cells + 1];
    let mut cell = Vec::with_capacity(n);
    for i in 0..n {
        let (cx, cy) = cell_of(i);
        let c = cy * ncx + cx;
        cell.push(c);
        start[c + 1] += 1;
    }
    for c in 0..n_cells {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; n];
    for (i, &c) in cell.iter().enumerate() {
        sorted[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }
    // Columns of cells to visit: three neighbours in x, or all when the period is narrow.
    let x_cols = |cx: usize| -> ([usize; 3], usize) {
        if ncx >= 3 {
            ([(cx + ncx - 1) % ncx, cx, (cx + 1) % ncx], 3)
        } else {
            ([0, 1, 2], ncx)
        }
    };
    // Rows of cells to visit: the neighbours in range between walls; three around the period
    // (or all when it is narrow) when periodic in y.
    let y_rows = |cy: usize| -> ([usize; 3], usize) {
        if domain.periodic_y {
            if ncy >= 3 {
                ([(cy + ncy - 1) % ncy, cy, (cy + 1) % ncy], 3)
            } else {
                ([0, 1, 2], ncy)
            }
        } else {
            let lo = cy.saturating_sub(1);
            let hi = (cy + 1).min(ncy - 1);
            ([lo, lo + 1, lo + 2], hi - lo + 1)
        }
    };
    list.csr_off.clear();
    list.csr_j.clear();
    list.csr_off.push(0);
    for i in 0..n_rows {
        let row_start = list.csr_j.len();
        let (cx, cy) = cell_of(i);
        let (rows, nrows) = y_rows(cy);
        for &cyy in &rows[..nrows] {
            let (cols, ncols) = x_cols(cx);
            for &cxx in &cols[..ncols] {
                let c = cyy * ncx + cxx;
                for &j in &sorted[start[c] as usize..start[c + 1] as usize] {
                    let j = j as usize;
                    if j != i && within(p, domain, i, j, kappa, skin) {
                        list.csr_j.push(j as u32);
                    }
                }
            }
        }
        list.csr_j[row_start..].sort_unstable();
        list.csr_off.push(list.csr_j.len() as u32);
    }
    list.finish(p);
}
