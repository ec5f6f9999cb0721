//! Hash of the state after some steps, for bit-identity checks between builds.
use sph_core::scene::Layout;
use sph_core::wall::WallKind;
use sph_core::{RunConfig, Scheme, System};
fn main() {
    let mut all = 0u64;
    for scheme in [Scheme::Sph, Scheme::Cspm, Scheme::Kgc, Scheme::Fpm] {
        for layout in [Layout::Lattice, Layout::mesh(0)] {
            for kind in [WallKind::Repulsive, WallKind::Morris, WallKind::Adami] {
                let mut cfg = RunConfig {
                    scheme,
                    layout,
                    ..Default::default()
                };
                cfg.wall = cfg.wall.with_kind(kind);
                let mut sys = System::new(cfg).unwrap();
                for _ in 0..300 {
                    sys.advance();
                }
                let h = sys.p.state_hash();
                println!("{scheme} {} {kind}: {h:016x}", layout.name());
                all ^= h.rotate_left(all.count_ones());
            }
        }
    }
    println!("all: {all:016x}");
}
