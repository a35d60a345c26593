//! Constrained linear MPC, solved by clarabel at every sample.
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
//! **Solver.** One clarabel solver for the run, updated with `update_q` /
//! `update_b` (presolve and zero-dropping off so updates are accepted).
//! Clarabel takes no warm start, so the previous solution is not shifted.
//! A solve that is not `Solved` (including `AlmostSolved`) applies the
//! discrete LQR law clipped to the force limit for that step and is counted
//! in [`MpcStats`]. The per-step path allocates nothing in this crate (the
//! solve-time log is preallocated for 65536 samples); clarabel's `solve`
//! itself may allocate (timers, info). Settings: clarabel's defaults except
//! iterative refinement, which is off (see `solver.rs`).
//!
//! # Formulation and speed
//!
//! The QP keeps the predicted states as variables (the sparse, banded
//! formulation in `qp.rs`). A condensed formulation (states eliminated with
//! the prediction matrices, so only `q` and the travel bounds move; 80
//! command variables, one max-over-the-horizon travel slack per corner) was
//! built and measured, and is slower with clarabel: its Hessian and every
//! travel row are dense in the commands, so QDLDL (clarabel's only direct
//! solver without the `faer-sparse` feature, which would compile a second
//! faer) factors a denser KKT matrix, and it took 13 interior-point
//! iterations per solve against 8.7. Mean solve time for horizon 20, full
//! model, ideal actuator, over one replay of 675 `double-bump-up` states
//! (release build, one process, 2-core machine shared with other builds,
//! load average about 8, so absolute times are inflated; the ratios are
//! the result):
//!
//! | formulation, settings | mean, ms | iterations |
//! |---|---|---|
//! | sparse, clarabel defaults (before) | 9.1 | 8.7 |
//! | sparse, iterative refinement off (now) | 6.2 | 8.7 |
//! | sparse, refinement off, tolerances 1e-7 | 5.6 | 8.0 |
//! | condensed, defaults | 17.5 | 13.0 |
//! | condensed, travel rows as 2-d second-order cones, refinement off | 9.5 | 13.2 |
//!
//! Most of a solve is the sparse LDL factorisation (54 % in a profile of
//! the condensed form), repeated once per iteration plus once for the
//! initial point. The 1 ms target for horizon 20 is not reached with
//! clarabel here; `benches/mpc.rs` measures one step and prints the
//! solve-time distribution (mean, p50, p99) from [`MpcStats`].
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
