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
//! inequality rows): about 8 us for horizon 20, no allocation. If every
//! command bound and every predicted travel holds there (`b - A z >= 0`),
//! that point satisfies the QP's KKT conditions with zero multipliers on
//! those rows (the slack rows take the slack cost's gradient `rho`), and the
//! QP is strictly convex: it is the solution, and clarabel is not called.
//! Any violated (or non-finite) row sends the sample to clarabel. On the
//! shortcut's steps the command equals clarabel's to its tolerances
//! (largest gap 3e-4 N on a `double-bump-up` run with an 800 N bound,
//! `tests/mpc.rs`); the recursion matches a dense KKT solve to 1e-9
//! (`unconstrained.rs`).
//!
//! Measured with `cargo bench --bench mpc` (horizon 20, 4 inputs, full
//! model, ideal actuator, one solve per 1 ms step over a closed-loop
//! `double-bump-up` run of 6001 steps; release build, one process, 2-core
//! machine shared with other builds, load average about 4.7, so absolute
//! times are inflated; the ratios are the result). Solve time per step (the
//! shortcut's recursion and bound check, then clarabel if needed):
//!
//! | force bound, solver | steps on the shortcut | mean, ms | p50, ms | p99, ms | heave Wk RMS, m/s^2 |
//! |---|---|---|---|---|---|
//! | 3000 N (default), clarabel every step | 0 % | 2.731 | 2.494 | 6.646 | 0.236719154 |
//! | 3000 N (default), shortcut | 99.5 % | 0.028 | 0.008 | 0.013 | 0.236719146 |
//! | 1000 N, clarabel every step | 0 % | 2.502 | 2.248 | 6.539 | 0.451479611 |
//! | 1000 N, shortcut | 85.8 % | 0.404 | 0.008 | 3.210 | 0.451479624 |
//!
//! Criterion, one MPC step replaying the default clarabel run's states
//! (forecast, QP refill and solve): 3.70 ms with clarabel every step, 45.5
//! us with the shortcut (81x). The heave Wk RMS moves by 3e-8 relative
//! (solver tolerance). The mean is under 1 ms while the shortcut takes most
//! steps; a step where a bound is active still costs a full clarabel solve
//! (about 2.5 ms here, 9-11 iterations: those are the harder QPs), which
//! sets the p99 once more than 1 % of the steps are constrained (the 1000 N
//! rows). On the default 10 ms sample the ignored test `solve_time_horizon_20`
//! saw 397 of 401 samples on the shortcut (full design model) and all 401
//! (reduced).
//!
//! **Clarabel.** The QP keeps the predicted states as variables (the
//! sparse, banded formulation in `qp.rs`). A condensed formulation (states
//! eliminated with the prediction matrices, so only `q` and the travel
//! bounds move; 80 command variables, one max-over-the-horizon travel slack
//! per corner) was built and measured, and is slower with clarabel: its
//! Hessian and every travel row are dense in the commands, so QDLDL
//! (clarabel's only direct solver without the `faer-sparse` feature, which
//! would compile a second faer) factors a denser KKT matrix, and it took 13
//! interior-point iterations per solve against 8.7. Mean clarabel solve
//! time for horizon 20, full model, ideal actuator, over one replay of 675
//! `double-bump-up` states (load average about 8, inflated times):
//!
//! | formulation, settings | mean, ms | iterations |
//! |---|---|---|
//! | sparse, clarabel defaults (before) | 9.1 | 8.7 |
//! | sparse, iterative refinement off (now) | 6.2 | 8.7 |
//! | sparse, refinement off, tolerances 1e-7 | 5.6 | 8.0 |
//! | condensed, defaults | 17.5 | 13.0 |
//! | condensed, travel rows as 2-d second-order cones, refinement off | 9.5 | 13.2 |
//!
//! A profile of the sparse solve (`perf`, clarabel every step) puts 56 % in
//! QDLDL's numeric factorisation and 21 % in its triangular solves, once
//! per iteration plus once for the initial point. Further settings, each
//! against the current ones in the same run (3 s of `double-bump-up` at
//! 1 ms, 1000 N bound, clarabel every step; mean time ratio, largest change
//! of the applied command): equilibration off 1.99x with 66 fallbacks
//! (rejected); all tolerances 1e-7 0.94x, 1.3 N; static regularisation
//! 1e-7 0.98x, 0.03 N; `max_step_fraction` 0.995 0.95x, 0.1 N. None was
//! worth its change of the command, so clarabel's settings are unchanged.
//!
//! ```
//! use fullcar_core::control::ControllerSpec;
//! use fullcar_core::scenario::{run_scenario, Scenario};
//! let mut s = Scenario::load("single-bump-up").unwrap();
//! s.sim.duration_s = 0.05;
//! let mut spec = ControllerSpec::of_kind("mpc");
//! spec.horizon = Some(5);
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
