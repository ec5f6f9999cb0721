//! Table 1's claim over a cell's members (Liu & Chang 2010, Sec. 4.2): v_max within 1 % of v0
//! at 10, 20 and 30 s and the L-inf error within 2 % at every sample from 1 s (each second's
//! largest in a thinned record), member by member, with a Wilson interval.

use super::{finished, CONFIDENCE};
use crate::analysis::stats::{wilson, Interval};
use crate::records::RunReport;
use crate::study::MemberRecord;
use serde::Serialize;
use sph_core::scene::SceneKind;

/// The paper's claim for FPM (section 4, Table 1: "within 1 %" to 30 s) held member by member:
/// v_max within [`CLAIM_VMAX`] of v0 at each of 10, 20 and 30 s, and the L-inf error within
/// [`CLAIM_LINF`] of v0 at every recorded sample from [`CLAIM_FROM_S`] (the flow developed)
/// to the horizon, the run not lost.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Claim {
    /// Finished members, and those that held the claim.
    pub n: usize,
    pub held: usize,
    pub interval: Interval,
    /// The largest |v_max / v0 - 1| at 10, 20 and 30 s over the members that reached them.
    pub worst_vmax: Option<f64>,
    /// The largest L-inf error from [`CLAIM_FROM_S`] over the members kept to the horizon.
    pub worst_linf: Option<f64>,
    /// The drift detector's tolerance on the profile's departure from its own reference window
    /// (of v0), for the page to set the two measures side by side.
    pub departure_tol: f64,
}

impl Claim {
    /// The claim held on every finished member (and there was one).
    pub fn held_by_all(&self) -> bool {
        self.n > 0 && self.held == self.n
    }
}

/// Table 1's tolerance on v_max, and the L-inf bound that goes with it throughout.
pub const CLAIM_VMAX: f64 = 0.01;

pub const CLAIM_LINF: f64 = 0.02;

/// From when the L-inf bound applies (s): the start-up has developed by then.
pub const CLAIM_FROM_S: f64 = 1.0;

/// The times of Table 1 (s).
pub const CLAIM_TIMES_S: [f64; 3] = [10.0, 20.0, 30.0];

/// The claim over the finished members of a cell of the paper's channel with a horizon of
/// 30 s or more; none otherwise.
pub(super) fn claim(recs: &[&MemberRecord], horizon: f64, tol: f64) -> Option<Claim> {
    let reports: Vec<&RunReport> = recs.iter().filter_map(|r| finished(r)).collect();
    let channel = reports
        .iter()
        .all(|r| r.case.config.scene.kind == SceneKind::Poiseuille);
    if reports.is_empty() || !channel || horizon < CLAIM_TIMES_S[2] - 1e-9 {
        return None;
    }
    let (mut held, mut worst_vmax, mut worst_linf) = (0, None::<f64>, None::<f64>);
    for r in &reports {
        let v0 = r.case.v0;
        let off: Vec<Option<f64>> = CLAIM_TIMES_S
            .iter()
            .map(|&t| {
                r.sample_reached(t, tol)
                    .map(|s| (s.vmax / v0 - 1.0).abs())
                    .filter(|x| x.is_finite())
            })
            .collect();
        for x in off.iter().flatten() {
            worst_vmax = Some(worst_vmax.map_or(*x, |w| w.max(*x)));
        }
        let lost = r.drift.divergence.is_some();
        let linf = r
            .samples
            .iter()
            .filter(|s| s.t >= CLAIM_FROM_S - 1e-9)
            // A thinned record's largest error since the sample before: the claim is checked
            // at every sample the run took, not only at those kept.
            .map(|s| s.linf_max.unwrap_or(s.linf_rel))
            .fold(None::<f64>, |m, x| Some(m.map_or(x, |m| m.max(x))));
        if !lost {
            if let Some(l) = linf {
                worst_linf = Some(worst_linf.map_or(l, |w| w.max(l)));
            }
        }
        let vmax_ok = off.iter().all(|x| x.is_some_and(|x| x <= CLAIM_VMAX));
        if !lost && vmax_ok && linf.is_some_and(|l| l <= CLAIM_LINF) {
            held += 1;
        }
    }
    let n = reports.len();
    Some(Claim {
        n,
        held,
        interval: wilson(held, n, CONFIDENCE),
        worst_vmax,
        worst_linf,
        departure_tol: reports[0].drift.criterion.departure_tol,
    })
}
