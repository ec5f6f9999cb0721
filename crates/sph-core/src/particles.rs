//! Structure-of-arrays particle storage: fluid particles first (indices 0..n_fluid), then wall
//! particles. Wall particles never move.

use serde::Serialize;

/// Which wall a wall particle belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Side {
    Bottom,
    Top,
}

/// All particles of a run.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    pub n_fluid: usize,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Velocity at the current synchronised time level (m/s).
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    /// Density at the current synchronised time level (kg/m^3).
    pub rho: Vec<f64>,
    /// Mass per unit depth (kg/m).
    pub mass: Vec<f64>,
    /// Smoothing length (m).
    pub h: Vec<f64>,
    /// For wall particles: the distance beyond the wall plane (m, >= 0), used by the Morris
    /// velocity extrapolation; 0 for fluid particles.
    pub wall_depth: Vec<f64>,
    /// For wall particles: which wall; `None` for fluid.
    pub side: Vec<Option<Side>>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Heap memory of the arrays (bytes).
    pub fn heap_bytes(&self) -> usize {
        [
            &self.x,
            &self.y,
            &self.vx,
            &self.vy,
            &self.rho,
            &self.mass,
            &self.h,
            &self.wall_depth,
        ]
        .iter()
        .map(|v| v.capacity() * 8)
        .sum::<usize>()
            + self.side.capacity() * std::mem::size_of::<Option<Side>>()
    }

    /// FNV-1a's step (xor, then multiply by the 64-bit FNV prime) over the 64 bits of every
    /// position, velocity and density, fluid and walls, a value at a time (not byte by byte,
    /// as FNV-1a proper and the fingerprint's `fnv` hasher go): the state as the golden hash
    /// files and a record's replay hash hold it. Two states with the same hash are, for any
    /// purpose here, the same bits.
    pub fn state_hash(&self) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325_u64;
        for v in self
            .x
            .iter()
            .chain(&self.y)
            .chain(&self.vx)
            .chain(&self.vy)
            .chain(&self.rho)
        {
            h = (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3);
        }
        h
    }

    pub fn n_wall(&self) -> usize {
        self.len() - self.n_fluid
    }

    /// 1/h when every particle has the same smoothing length (the lattice): then 1/h_ij is a
    /// constant and the pair loops skip a division.
    pub fn uniform_inv_h(&self) -> Option<f64> {
        let h0 = *self.h.first()?;
        self.h.iter().all(|&v| v == h0).then(|| 1.0 / h0)
    }

    /// Append one particle; fluid particles must all be pushed before any wall particle.
    #[allow(clippy::too_many_arguments)]
    pub fn push(&mut self, x: f64, y: f64, rho: f64, mass: f64, h: f64, wall: Option<(Side, f64)>) {
        match wall {
            None => {
                assert_eq!(
                    self.n_fluid,
                    self.len(),
                    "fluid particles must precede wall particles"
                );
                self.n_fluid += 1;
                self.wall_depth.push(0.0);
                self.side.push(None);
            }
            Some((side, depth)) => {
                self.wall_depth.push(depth);
                self.side.push(Some(side));
            }
        }
        self.x.push(x);
        self.y.push(y);
        self.vx.push(0.0);
        self.vy.push(0.0);
        self.rho.push(rho);
        self.mass.push(mass);
        self.h.push(h);
    }
}
