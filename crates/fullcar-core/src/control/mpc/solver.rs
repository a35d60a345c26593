//! Clarabel behind a small interface: one solver object for the whole run,
//! refilled with `update_q` / `update_b` every step.
//!
//! Clarabel is an interior-point method and takes no primal/dual warm
//! start; the "warm" part is reusing the solver object (equilibration,
//! symbolic KKT factorisation and every buffer), so that a step only
//! rescales the new `q`, `b` and runs the iterations.
//!
//! Settings: clarabel's defaults (tolerances 1e-8, equilibration, static
//! regularisation 1e-8, QDLDL, the only direct solver without extra
//! features) except iterative refinement, which is off: on this problem
//! its extra KKT products and triangular solves after every factorisation
//! cost more than the change they make to the command is worth; looser
//! tolerances move the command more than they save, so the defaults stay
//! (BENCHMARKS.md, Tried and did not pay).

use super::qp::MpcQp;
use crate::error::{Error, Result};
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus};

/// How one solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Outcome {
    Solved,
    Inaccurate,
    Failed,
}

pub(crate) struct QpSolver {
    solver: DefaultSolver<f64>,
}

impl QpSolver {
    /// A solver for `qp` (its current `q`, `b`), at most `max_iter` iterations.
    pub fn new(qp: &MpcQp, max_iter: u32) -> Result<Self> {
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(max_iter)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_threads(1)
            .iterative_refinement_enable(false)
            .build()
            .map_err(|e| Error::NoSolution(format!("MPC solver settings: {e}")))?;
        let solver = DefaultSolver::new(&qp.p, &qp.q, &qp.a, &qp.b, &qp.cones, settings)
            .map_err(|e| Error::NoSolution(format!("MPC solver setup: {e}")))?;
        if !solver.is_data_update_allowed() {
            return Err(Error::NoSolution("MPC solver refuses data updates".into()));
        }
        Ok(Self { solver })
    }

    /// Loads `q`, `b` and solves.
    // clarabel implements its update trait for `Vec`, not for `[f64]` by value.
    #[allow(clippy::ptr_arg)]
    pub fn solve(&mut self, q: &Vec<f64>, b: &Vec<f64>) -> Outcome {
        if self.solver.update_q(q).is_err() || self.solver.update_b(b).is_err() {
            return Outcome::Failed;
        }
        self.solver.solve();
        match self.solver.solution.status {
            SolverStatus::Solved => Outcome::Solved,
            SolverStatus::AlmostSolved => Outcome::Inaccurate,
            _ => Outcome::Failed,
        }
    }

    /// The primal solution of the last solve.
    pub fn x(&self) -> &[f64] {
        &self.solver.solution.x
    }

    /// Iterations of the last solve.
    pub fn iterations(&self) -> u32 {
        self.solver.solution.iterations
    }
}
