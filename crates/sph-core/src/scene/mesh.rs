//! The paper's irregular layout (section 3.3, Fig. 2b): one particle at the centroid of each
//! triangle of a quality Delaunay mesh of the fluid rectangle.
//!
//! The paper meshed with the Matlab PDE toolbox, which is not available; any quality mesh with
//! about 1040 triangles (the paper's count) serves. This one is `spade`'s constrained Delaunay refinement (Ruppert-type:
//! minimum-angle and maximum-area limits, robust predicates, no unsafe code), chosen because it
//! is pure Rust, deterministic and guarantees the angle bound it is given.
//!
//! The mesh is built in units of dx, with boundary vertices every dx, so that spade's area limit
//! reads in dx^2. The seed enters as a few interior Steiner points, at least 5 dx from each other
//! and 2 dx from the boundary, inserted before refinement: refinement then grows a different
//! mesh around them with the same quality guarantees (another seed: nearly every triangle
//! differs, the minimum angle and the area range stay the same). Jittering the boundary or
//! inserting many close points instead was tried and spoils the quality (angles to 16 degrees,
//! areas to 0.05 dx^2).

use serde::{Deserialize, Serialize};
use spade::Triangulation;
use spade::{AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters};

/// Mesh-generation parameters. The defaults give 1020-1080 triangles (the paper: 1040) with
/// areas 0.42-1.25 dx^2 and every angle at least 28 degrees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeshParams {
    /// Seed of the interior Steiner points.
    pub seed: u64,
    /// Largest triangle area, in dx^2.
    pub max_area: f64,
    /// Smallest angle the refinement guarantees (degrees; spade proves termination to ~30).
    pub min_angle_deg: f64,
    /// Seeded interior points inserted before refinement (0: the unseeded mesh).
    pub seed_points: usize,
    /// h_i = h_factor sqrt(A_i). `None`: 2 / sqrt(pi), the paper's "diameter of the circle with
    /// the triangle's area".
    pub h_factor: Option<f64>,
}

impl Default for MeshParams {
    fn default() -> Self {
        MeshParams {
            seed: 0,
            max_area: 1.25,
            min_angle_deg: 28.0,
            seed_points: 3,
            h_factor: None,
        }
    }
}

impl MeshParams {
    /// h_i / sqrt(A_i).
    pub fn h_factor(&self) -> f64 {
        self.h_factor.unwrap_or(2.0 / std::f64::consts::PI.sqrt())
    }
}

/// One triangle of the mesh, in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    pub vertices: [(f64, f64); 3],
}

impl Triangle {
    pub fn area(&self) -> f64 {
        let [a, b, c] = self.vertices;
        0.5 * ((b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1)).abs()
    }

    pub fn centroid(&self) -> (f64, f64) {
        let [a, b, c] = self.vertices;
        ((a.0 + b.0 + c.0) / 3.0, (a.1 + b.1 + c.1) / 3.0)
    }

    /// The smallest interior angle (degrees).
    pub fn min_angle_deg(&self) -> f64 {
        let v = self.vertices;
        (0..3)
            .map(|k| {
                let (a, b, c) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
                let (ux, uy, wx, wy) = (b.0 - a.0, b.1 - a.1, c.0 - a.0, c.1 - a.1);
                let cos = (ux * wx + uy * wy) / ((ux * ux + uy * uy) * (wx * wx + wy * wy)).sqrt();
                cos.clamp(-1.0, 1.0).acos().to_degrees()
            })
            .fold(180.0, f64::min)
    }
}

/// Why a mesh could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("mesh generation failed: {0}")]
pub struct MeshError(pub String);

/// Mesh the rectangle [0, width] x [0, gap] (metres) with lattice spacing dx.
pub fn triangulate(
    width: f64,
    gap: f64,
    dx: f64,
    params: &MeshParams,
) -> Result<Vec<Triangle>, MeshError> {
    use rand::{Rng, SeedableRng};
    let (w, g) = (width / dx, gap / dx);
    let err = |e: spade::InsertionError| MeshError(format!("{e:?}"));
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    // Boundary polygon, counter-clockwise, a vertex every dx.
    let corners: [(f64, f64); 4] = [(0.0, 0.0), (w, 0.0), (w, g), (0.0, g)];
    let mut boundary = Vec::new();
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        let len: f64 = (b.0 - a.0).hypot(b.1 - a.1);
        let n = len.round().max(1.0) as usize;
        for s in 0..n {
            let t = s as f64 / n as f64;
            boundary.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
        }
    }
    let handles = boundary
        .iter()
        .map(|&(x, y)| cdt.insert(Point2::new(x, y)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    for k in 0..handles.len() {
        cdt.add_constraint(handles[k], handles[(k + 1) % handles.len()]);
    }
    // Seeded Steiner points: rejection sampling, well apart and off the boundary.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(params.seed);
    let mut steiner: Vec<(f64, f64)> = Vec::new();
    let (margin, apart) = (2.0, 5.0);
    let mut tries = 0;
    let room = w > 2.0 * margin && g > 2.0 * margin;
    while room && steiner.len() < params.seed_points && tries < 10_000 {
        tries += 1;
        let q = (
            rng.random_range(margin..w - margin),
            rng.random_range(margin..g - margin),
        );
        if steiner
            .iter()
            .all(|s| (s.0 - q.0).hypot(s.1 - q.1) >= apart)
        {
            steiner.push(q);
        }
    }
    for &(x, y) in &steiner {
        cdt.insert(Point2::new(x, y)).map_err(err)?;
    }
    let result = cdt.refine(
        RefinementParameters::<f64>::new()
            .with_angle_limit(AngleLimit::from_deg(params.min_angle_deg))
            .with_max_allowed_area(params.max_area)
            .with_max_additional_vertices(100 * (w * g) as usize)
            .exclude_outer_faces(true),
    );
    if !result.refinement_complete {
        return Err(MeshError(
            "refinement stopped at its vertex budget".to_string(),
        ));
    }
    let tris = cdt
        .inner_faces()
        .filter(|f| !result.excluded_faces.contains(&f.fix()))
        .map(|f| {
            let v = f.vertices().map(|v| {
                let p = v.position();
                (p.x * dx, p.y * dx)
            });
            Triangle { vertices: v }
        })
        .collect();
    Ok(tris)
}
