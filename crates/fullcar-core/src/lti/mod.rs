//! Linear time-invariant systems: the [`StateSpace`] type and the numerical
//! toolbox built on faer's dense decompositions.
//!
//! Conventions follow python-control where the concept is the same:
//! `lyap(A, Q)` solves `A X + X A' + Q = 0`, `care(A, B, Q, R, N)` returns the
//! stabilising solution with the gain `K = R^-1 (B' X + N')`.

pub mod balance;
pub mod care;
pub mod check;
pub mod dare;
mod hessenberg_qr;
mod statespace;
pub mod lyap;
pub mod riccati;
pub mod schur;

pub use care::care;
pub use dare::dare;
pub use lyap::{dlyap, lyap, sylvester, LyapSolution};
pub use riccati::{RiccatiSolution, RiccatiStatus};
pub use schur::{complex_schur, complex_schur_cplx, ComplexSchur};
pub use statespace::StateSpace;
