//! A small seeded particle swarm (global-best topology, inertia weight),
//! evaluating each generation in parallel.
//!
//! Velocity update (Clerc-Kennedy constants `w = 0.7298`,
//! `c1 = c2 = 1.49618`): `v = w v + c1 r1 (p_best - x) + c2 r2 (g_best - x)`,
//! `r1, r2 ~ U(0, 1)` per component; `x += v`, clamped to the bounds (the
//! velocity component is zeroed where it hits one). Random numbers come
//! from a ChaCha8 stream seeded with `seed` and are drawn serially, and the
//! costs of a generation are collected in particle order, so a seed gives
//! the same result whatever the thread count.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

const W: f64 = 0.7298;
const C: f64 = 1.49618;

/// The outcome of a swarm run.
#[derive(Debug, Clone, PartialEq)]
pub struct PsoResult {
    /// Best position found.
    pub best_x: Vec<f64>,
    /// Its cost.
    pub best_cost: f64,
    /// Best cost after each generation.
    pub history: Vec<f64>,
    /// Cost evaluations made.
    pub evaluations: usize,
}

/// Minimises `cost` over the box `bounds` with `particles` particles for
/// `generations` generations. Particle 0 starts at `start` (whose cost,
/// when known, is `start_cost` and is not evaluated again); the others
/// start uniformly in the box. A non-finite cost counts as worse than any
/// finite one.
///
/// ```
/// use fullcar_core::tune::particle_swarm;
/// let f = |x: &[f64]| (x[0] - 1.0).powi(2) + (x[1] + 2.0).powi(2);
/// let r = particle_swarm(&[(-5.0, 5.0), (-5.0, 5.0)], &[0.0, 0.0], None, 16, 40, 3, &f);
/// assert_eq!(r.evaluations, 640);
/// assert!(r.best_cost < 1e-3, "{}", r.best_cost);
/// ```
pub fn particle_swarm(
    bounds: &[(f64, f64)],
    start: &[f64],
    start_cost: Option<f64>,
    particles: usize,
    generations: usize,
    seed: u64,
    cost: &(dyn Fn(&[f64]) -> f64 + Sync),
) -> PsoResult {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = particles.max(1);
    let mut x: Vec<Vec<f64>> = (0..n)
        .map(|p| {
            bounds
                .iter()
                .enumerate()
                .map(|(d, &(lo, hi))| if p == 0 { start[d].clamp(lo, hi) } else { rng.random_range(lo..=hi) })
                .collect()
        })
        .collect();
    let mut v: Vec<Vec<f64>> =
        (0..n).map(|_| bounds.iter().map(|&(lo, hi)| 0.2 * (hi - lo) * rng.random_range(-1.0..=1.0)).collect()).collect();
    let key = |c: f64| if c.is_finite() { c } else { f64::INFINITY };
    let mut evaluations = 0;
    let mut costs: Vec<f64> = x
        .par_iter()
        .enumerate()
        .map(|(p, xp)| match (p, start_cost) {
            (0, Some(c)) => c,
            _ => cost(xp),
        })
        .collect();
    evaluations += n - usize::from(start_cost.is_some());
    let mut p_best = x.clone();
    let mut p_cost: Vec<f64> = costs.iter().map(|c| key(*c)).collect();
    let (mut g, mut g_cost) = (0, p_cost[0]);
    for (p, c) in p_cost.iter().enumerate() {
        if *c < g_cost {
            (g, g_cost) = (p, *c);
        }
    }
    let mut g_best = p_best[g].clone();
    let mut history = vec![g_cost];
    for _ in 1..generations.max(1) {
        for p in 0..n {
            for (d, &(lo, hi)) in bounds.iter().enumerate() {
                let (r1, r2): (f64, f64) = (rng.random(), rng.random());
                v[p][d] = W * v[p][d] + C * r1 * (p_best[p][d] - x[p][d]) + C * r2 * (g_best[d] - x[p][d]);
                let moved = x[p][d] + v[p][d];
                x[p][d] = moved.clamp(lo, hi);
                if x[p][d] != moved {
                    v[p][d] = 0.0;
                }
            }
        }
        costs = x.par_iter().map(|xp| cost(xp)).collect();
        evaluations += n;
        for p in 0..n {
            let c = key(costs[p]);
            if c < p_cost[p] {
                p_cost[p] = c;
                p_best[p] = x[p].clone();
            }
            if c < g_cost {
                g_cost = c;
                g_best = x[p].clone();
            }
        }
        history.push(g_cost);
    }
    PsoResult { best_x: g_best, best_cost: g_cost, history, evaluations }
}
