//! Constrained linear MPC: at every sample the exact solution of its QP,
//! in closed form when no bound is active, else by clarabel.
//!
//! **Model.** The LQR's design model (`design_model` full or reduced,
//! `include_actuator_dynamics` on or off: the same [`LqrSpec`](crate::control::LqrSpec)),
//! discretised by ZOH at the MPC sample time `Ts` (`sample_time_s`, a whole
//! multiple of the simulation step, the command being held between
//! samples; default [`DEFAULT_SAMPLE_TIME_S`] = 10 ms, i.e. a 0.2 s
//! look-ahead with the default horizon of 20). Its road inputs are the disturbance; their
//! forecast is described under [Road forecast](#road-forecast).
//!
//! **Cost.** The LQR's quadratic cost (`weights`: Q, R, N, e.g. the ride
//! cost with its feed-through cross term) with the rectangle rule: the
//! stage cost is `Ts (x'Qx + 2x'Nu + u'Ru)`, the terminal cost `x'X x` with
//! `X` the DARE solution of the discrete model with those stage weights
//! (both divided by `Ts`, which does not change the minimiser). States are
//! measured from the car's steady state on the forecast road,
//! `x_ss = (I - Ad)^-1 Bw w` (for the ride cost exactly the cost of the
//! outputs, tyre deflection being relative to the road). With no constraint
//! active and a zero road, the first move is therefore exactly the discrete
//! LQR law `u = -K x` ([`Mpc::lqr_gain`]) at any horizon.
//!
//! **Constraints.** Hard: `|u| <= mpc_force_limit_n` (default: the
//! scenario's `actuator.force_limit_n`, else [`DEFAULT_MPC_FORCE_LIMIT_N`]).
//! Soft: `|susp_defl_*| <= travel_limit_m` (default the vehicle's
//! `rattle_space_m`) at every predicted step, with slacks `e >= 0` (in
//! units of the limit) costing `travel_penalty (e + e^2)`, so that the QP is
//! always feasible.
//!
//! **State.** The plant's true state mapped onto the design states by name
//! (and through `T_left` when reduced); no observer.
//!
//! # Road forecast
//!
//! The controller reads the current road height under each wheel from the
//! plant outputs (`wheel_z_* - tyre_defl_*`) and holds it constant over the
//! horizon, unless `rear_preview = true` (the rear wheels get the front
//! wheels' past road, delay `wheelbase / speed`, from a ring buffer) or
//! `preview_s > 0` (a look-ahead sensor measures the front road that far
//! ahead; the only case where the scenario road is read).
//!
//! **Solver.** Each sample first computes the QP's minimiser without its
//! inequalities (a Riccati recursion on the QP's own data, `unconstrained.rs`)
//! and checks every bound on it; if none is violated, that point is the
//! QP's exact solution and is applied (counted in
//! [`MpcStats::unconstrained`]; `MpcOptions::unconstrained_shortcut = false`
//! turns this off). Otherwise one clarabel solver for the run, updated with
//! `update_q` / `update_b` (presolve and zero-dropping off so updates are
//! accepted), solves the QP. Clarabel takes no warm start, so the previous
//! solution is not shifted.
//! A solve that is not `Solved` (including `AlmostSolved`) applies the
//! discrete LQR law clipped to the force limit for that step and is counted
//! in [`MpcStats`]. The per-step path allocates nothing in this crate (the
//! solve-time log is preallocated for 65536 samples); clarabel's `solve`
//! itself may allocate (timers, info). Settings: clarabel's defaults except
//! iterative refinement, which is off (see `solver.rs`).
//!
//! # Formulation and speed
//!
//! **Unconstrained shortcut.** Without its inequalities (slacks at zero)
//! the QP is an equality-constrained LQ problem, whose minimiser follows
//! from a backward Riccati recursion: the gains are fixed (computed once at
//! construction, stage by stage from the terminal weight), and each sample
//! runs only the linear part on the filled `q`, `b` and a forward pass,
//! `O(H n^2)`, then checks every inequality row (a row-major copy of `A`'s
//! inequality rows), without allocating. If every command bound and every
//! predicted travel holds there (`b - A z >= 0`), that point satisfies the
//! QP's KKT conditions with zero multipliers on those rows (the slack rows
//! take the slack cost's gradient `rho`), and the QP is strictly convex: it
//! is the solution, and clarabel is not called.
//! Any violated (or non-finite) row sends the sample to clarabel. On the
//! shortcut's steps the command equals clarabel's to its tolerances
//! (largest gap 3e-4 N on a `double-bump-up` run with an 800 N bound,
//! `tests/mpc.rs`); the recursion matches a dense KKT solve to 1e-9
//! (`unconstrained.rs`).
//!
//! **Speed.** The shortcut's steps cost a Riccati recursion and a bound
//! check; a step where a bound is active costs a full clarabel solve (the
//! harder QPs), so the mean follows the share of constrained steps and the
//! p99 is set by clarabel once more than about 1 % of the steps are
//! constrained. The solve-time distribution with and without the shortcut,
//! at the default and at a tight force bound, is in BENCHMARKS.md (MPC);
//! `cargo bench --bench mpc` prints it.
//!
//! **Clarabel.** The QP keeps the predicted states as variables (the
//! sparse, banded formulation in `qp.rs`). A condensed formulation (states
//! eliminated with the prediction matrices, so only `q` and the travel
//! bounds move; one max-over-the-horizon travel slack per corner) was tried
//! and is slower with clarabel: its Hessian and every travel row are dense
//! in the commands, so QDLDL (clarabel's only direct solver without the
//! `faer-sparse` feature, which would compile a second faer) factors a
//! denser KKT matrix and needs more interior-point iterations
//! (BENCHMARKS.md, Tried and did not pay).
//!
//! Most of a clarabel step is QDLDL's numeric factorisation and triangular
//! solves, once per iteration plus once for the initial point; none of the
//! other settings tried (equilibration, tolerances, regularisation, step
//! fraction) was worth its change of the command, so clarabel's numerical
//! settings are its defaults but for refinement (BENCHMARKS.md, Tried and
//! did not pay; Known effects).
//!
//! ```
//! use fullcar_core::control::{ControllerSpec, MpcControllerSpec};
//! use fullcar_core::scenario::{run_scenario, Scenario};
//! let mut s = Scenario::load("single-bump-up").unwrap();
//! s.sim.duration_s = 0.05;
//! let spec = ControllerSpec::Mpc(MpcControllerSpec { horizon: Some(5), ..Default::default() });
//! let out = run_scenario(&s, Some(&spec)).unwrap();
//! let stats = out.controller_stats.unwrap();
//! assert_eq!(stats["mpc_failed"], 0.0);
//! assert!(stats["mpc_solved"] > 0.0);
//! // Of the solved steps, those with no active bound skipped clarabel.
//! assert!(stats["mpc_unconstrained"] <= stats["mpc_solved"]);
//! ```

mod controller;
mod model;
mod preview;
mod qp;
mod solver;
mod stats;
mod unconstrained;

pub use controller::{
    Mpc, MpcOptions, DEFAULT_HORIZON, DEFAULT_MAX_ITERATIONS, DEFAULT_MPC_FORCE_LIMIT_N, DEFAULT_SAMPLE_TIME_S,
    DEFAULT_TRAVEL_PENALTY,
};
pub use stats::{MpcStats, MPC_STEP_COUNTS};
