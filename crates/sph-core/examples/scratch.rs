use sph_core::neighbours::NO_MIRROR;
use sph_core::{RunConfig, Scheme, System};
fn main() {
    for scheme in [Scheme::Sph, Scheme::Fpm] {
        let mut sys = System::new(RunConfig {
            scheme,
            ..Default::default()
        })
        .unwrap();
        for _ in 0..2000 {
            sys.advance();
        }
        let nl = &sys.nl;
        let (mut copy, mut all) = (0, 0);
        for i in 0..nl.n_rows() {
            for e in nl.row_padded(i).step_by(4) {
                all += 1;
                if (0..4).all(|l| nl.mirror()[e + l] != NO_MIRROR) {
                    copy += 1;
                }
            }
        }
        println!("{scheme}: {copy} of {all} chunks copied");
    }
}
