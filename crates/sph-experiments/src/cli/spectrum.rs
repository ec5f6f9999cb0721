//! `sphx spectrum`: the eigenvalues of the rates' Jacobian along a run (default case: FPM from
//! the mesh).

use super::case_opts::CaseOpts;
use crate::run::Progress;
use crate::setup::Run;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SpectrumArgs {
    /// Times (s) at which to take the spectrum.
    #[arg(long, value_delimiter = ',', default_value = "0,5,10,15,17")]
    pub times: Vec<f64>,
    /// Output directory [default: out/spectrum, or out/spectrum-<option>-<value>... with
    /// options].
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub opts: CaseOpts,
}

pub fn run(a: SpectrumArgs) -> anyhow::Result<()> {
    let SpectrumArgs { times, out, opts } = a;
    opts.check()?;
    let (cfg, applied) = opts.apply(Run::FpmMesh.config())?;
    opts.refuse_unused(&applied)?;
    let out = out.unwrap_or_else(|| match opts.suffix() {
        Some(suffix) => super::default_out(format!("spectrum-{suffix}")),
        None => super::default_out("spectrum"),
    });
    let progress = Progress::new(opts.quiet);
    let r = crate::analysis::spectrum::spectrum(cfg, &times, &out, &progress)?;
    for s in &r.times {
        println!(
            "t = {:.2} s: L-inf {:.2} %, max Re(lambda) = {:.4e} 1/s, {} growing modes (tolerance {:.1e}), min Re {:.3e} 1/s",
            s.t,
            100.0 * s.linf_rel,
            s.max_re,
            s.n_growing,
            s.tolerance,
            s.min_re
        );
        if let Some(m) = &s.mode {
            println!(
                "    fastest mode: growth {:.3} 1/s, frequency {:.3} rad/s, {:.0} % in velocity, carried by ~{:.1} particles, largest at particle {} (x {:.2} dx, y {:.2} dx, h {:.2} dx)",
                m.growth_rate,
                m.frequency,
                100.0 * m.velocity_fraction,
                m.participation,
                m.particle,
                m.x_rel,
                m.y_rel,
                m.h_rel
            );
        }
    }
    println!("spectrum: {}; wrote {}", r.outcome, out.display());
    Ok(())
}
