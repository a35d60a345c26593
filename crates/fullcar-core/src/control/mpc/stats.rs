//! Per-step solver statistics of an MPC run.

use std::collections::BTreeMap;

/// The step counts of [`MpcStats::to_map`] (deterministic, unlike the
/// solve times): QPs solved, solved inaccurately, and failed (infeasible or
/// not converged); the last two steps use the LQR fallback. Sweeps record them
/// per run as `controller.<name>` columns.
pub const MPC_STEP_COUNTS: [&str; 3] = ["mpc_solved", "mpc_inaccurate", "mpc_failed"];

/// What the MPC's solver did over a run: how many steps solved (by
/// clarabel, or exactly by the unconstrained shortcut when no bound is
/// active: `unconstrained`, a subset of `solved`), solved inaccurately, or
/// failed (both of the latter fall back to the saturated discrete LQR law
/// for that step), and the wall time of every solve (the shortcut and its
/// bound check, then, if needed, clarabel's data update and interior-point
/// solve), s.
///
/// ```
/// use fullcar_core::control::MpcStats;
/// let s = MpcStats { solved: 3, solve_times_s: vec![3e-4, 1e-4, 2e-4], ..Default::default() };
/// assert_eq!(s.percentile_s(50.0), Some(2e-4));
/// assert_eq!(s.percentile_s(99.0), Some(3e-4));
/// assert_eq!(s.to_map()["mpc_solved"], 3.0);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MpcStats {
    /// Steps whose QP was solved: by clarabel to full accuracy, or exactly
    /// by the unconstrained shortcut.
    pub solved: usize,
    /// Of `solved`, the steps on which no bound was active, so that the
    /// unconstrained minimiser was the solution and clarabel was not called.
    pub unconstrained: usize,
    /// Solves that ended `AlmostSolved` (reduced accuracy): fell back to LQR.
    pub inaccurate: usize,
    /// Solves that failed (iteration or time limit, numerical error,
    /// infeasibility, refused data update): fell back to LQR.
    pub failed: usize,
    /// Interior-point iterations over all clarabel solves.
    pub iterations: u64,
    /// Wall time of each solve, s, in step order.
    pub solve_times_s: Vec<f64>,
}

impl MpcStats {
    /// Number of solves attempted.
    pub fn solves(&self) -> usize {
        self.solved + self.inaccurate + self.failed
    }

    /// Steps that called clarabel (not solved by the shortcut).
    pub fn clarabel_solves(&self) -> usize {
        self.solves() - self.unconstrained
    }

    /// Steps that fell back to the LQR law.
    pub fn fallbacks(&self) -> usize {
        self.inaccurate + self.failed
    }

    /// The `p`-th percentile (nearest rank, `0 < p <= 100`) of the solve
    /// times, s; `None` without solves or for `p` out of range.
    pub fn percentile_s(&self, p: f64) -> Option<f64> {
        if self.solve_times_s.is_empty() || !(p > 0.0 && p <= 100.0) {
            return None;
        }
        let mut t = self.solve_times_s.clone();
        t.sort_by(f64::total_cmp);
        let rank = ((p / 100.0) * t.len() as f64).ceil() as usize;
        Some(t[rank.clamp(1, t.len()) - 1])
    }

    /// Mean solve time, s.
    pub fn mean_s(&self) -> Option<f64> {
        let n = self.solve_times_s.len();
        (n > 0).then(|| self.solve_times_s.iter().sum::<f64>() / n as f64)
    }

    /// Flat summary: `mpc_solved`, `mpc_inaccurate`, `mpc_failed` (the
    /// [`MPC_STEP_COUNTS`]),
    /// `mpc_unconstrained`, `mpc_iterations_mean` (per clarabel solve),
    /// `mpc_solve_time_{mean,p50,p99,max}_s` (over every step).
    pub fn to_map(&self) -> BTreeMap<String, f64> {
        let mut m = BTreeMap::new();
        m.insert("mpc_solved".into(), self.solved as f64);
        m.insert("mpc_inaccurate".into(), self.inaccurate as f64);
        m.insert("mpc_failed".into(), self.failed as f64);
        m.insert("mpc_unconstrained".into(), self.unconstrained as f64);
        if let Some(mean) = self.mean_s() {
            m.insert("mpc_iterations_mean".into(), self.iterations as f64 / self.clarabel_solves().max(1) as f64);
            m.insert("mpc_solve_time_mean_s".into(), mean);
            for (k, p) in [("p50", 50.0), ("p99", 99.0), ("max", 100.0)] {
                if let Some(v) = self.percentile_s(p) {
                    m.insert(format!("mpc_solve_time_{k}_s"), v);
                }
            }
        }
        m
    }
}
