//! A configuration in words, the one place it is written: the scene where it is not the paper's,
//! the scheme, the layout, the walls and the equation of state always, then every choice that
//! differs from the paper's.

use sph_core::scene::{Layout, SceneKind};
use sph_core::{DensityModel, RunConfig};

/// The choices that set a run apart, in words; the paper's defaults are left unsaid.
pub fn describe(c: &RunConfig) -> String {
    let mut s = if c.scene.has_walls() {
        format!(
            "{} from the {}, {} wall, {} EOS",
            c.scheme.name().to_uppercase(),
            c.layout.name(),
            c.wall.treatment.name(),
            c.eos.name()
        )
    } else {
        format!(
            "{} from the {}, no walls, {} EOS",
            c.scheme.name().to_uppercase(),
            c.layout.name(),
            c.eos.name()
        )
    };
    if c.scene.kind != SceneKind::default() {
        s = format!("{} flow: {s}", c.scene.kind.name());
    }
    if let Layout::Mesh(m) = c.layout {
        s += &format!(" (seed {})", m.seed);
    }
    if c.density != DensityModel::Continuity {
        s += &format!(", density {}", c.density.name());
    }
    for words in c.optional().iter().filter_map(|t| t.describe()) {
        s += &format!(", {words}");
    }
    let d = RunConfig::default();
    if c.kernel != d.kernel {
        s += &format!(", {} kernel", c.kernel.name());
    }
    if c.h_ratio != d.h_ratio {
        s += &format!(", h = {} dx", c.h_ratio);
    }
    if c.sound_speed != d.sound_speed {
        s += &format!(", c = {:.3e} m/s", c.sound_speed());
    }
    if c.dt != d.dt {
        s += &format!(", dt = {:e} s", c.dt);
    }
    s
}
