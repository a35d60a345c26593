//! The lean form of [`simulate_batch`](super::batch::simulate_batch): runs
//! under a static gain without active limits on the full car's input
//! layout, [`LEAN_LANES`] at a time.
//!
//! Each lane does what the lean loop of [`simulate`](super::simulate) does
//! (see its docs): the states alone are stepped,
//! `x+ = (Ad - Bd_u K) x + Bd_w w_road`, here for all lanes at once in
//! structure-of-arrays form (every matrix entry a vector across the runs:
//! the step is a throughput-bound sequence of fused multiply-adds instead
//! of one run's dependent chain). Each lane samples its road a block of
//! steps at a time and logs its block of states as the one-by-one loop does
//! (commands `-K x`, road, outputs formed for the block), so a lane's
//! result equals `simulate`'s up to the rounding of the fused products
//! (tested to 1e-12 relative).

use super::batch::{BatchRun, SoaMat, ROW_BLOCK};
use super::closed_loop::{canonical_road_values, diverged, DIVERGENCE_LIMIT};
use super::record::{Recorder, CHUNK};
use super::result::SimResult;
use super::run::RoadBlock;
use super::settings::SimSettings;
use crate::error::{Error, Result};
use crate::lti::check::slice_all_within;
use crate::lti::{c2d_state, transpose, ColMajor, Path};
use faer::Mat;

/// Runs stepped together by the lean batch (one AVX-512 register of
/// `f64`, two AVX2 registers).
pub(super) const LEAN_LANES: usize = 8;

type Lanes = [f64; LEAN_LANES];

/// A matrix of the lean lanes' runs.
type Soa = SoaMat<LEAN_LANES>;

/// `y = A x + B w` over the lanes, a block of [`ROW_BLOCK`] rows at a time
/// with its sums in registers (portable code).
fn step_portable(a: &Soa, x: &[Lanes], b: &Soa, w: &[Lanes], y: &mut [Lanes]) {
    for r0 in (0..a.rows).step_by(ROW_BLOCK) {
        let mut acc = [[0.0; LEAN_LANES]; ROW_BLOCK];
        for (m, v) in [(a, x), (b, w)] {
            for (j, vj) in v[..m.cols].iter().enumerate() {
                let col = &m.data[j * m.stride + r0..j * m.stride + r0 + ROW_BLOCK];
                for (acc_r, col_r) in acc.iter_mut().zip(col) {
                    for l in 0..LEAN_LANES {
                        acc_r[l] += col_r[l] * vj[l];
                    }
                }
            }
        }
        let end = a.rows.min(r0 + ROW_BLOCK);
        y[r0..end].copy_from_slice(&acc[..end - r0]);
    }
}

/// [`step_portable`] with each lane vector one 8-lane register and fused
/// multiply-adds.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn step_avx512(a: &Soa, x: &[Lanes], b: &Soa, w: &[Lanes], y: &mut [Lanes]) {
    use std::arch::x86_64::*;
    for r0 in (0..a.rows).step_by(ROW_BLOCK) {
        let mut acc = [_mm512_setzero_pd(); ROW_BLOCK];
        for (m, v) in [(a, x), (b, w)] {
            for (j, vj) in v[..m.cols].iter().enumerate() {
                let col = &m.data[j * m.stride + r0..j * m.stride + r0 + ROW_BLOCK];
                // SAFETY: each `Lanes` holds the 8 entries a register loads.
                let vj = unsafe { _mm512_loadu_pd(vj.as_ptr()) };
                for (acc_r, col_r) in acc.iter_mut().zip(col) {
                    // SAFETY: as above.
                    *acc_r = _mm512_fmadd_pd(unsafe { _mm512_loadu_pd(col_r.as_ptr()) }, vj, *acc_r);
                }
            }
        }
        let end = a.rows.min(r0 + ROW_BLOCK);
        for (y_r, acc_r) in y[r0..end].iter_mut().zip(&acc) {
            // SAFETY: as above.
            unsafe { _mm512_storeu_pd(y_r.as_mut_ptr(), *acc_r) };
        }
    }
}

/// [`step_avx512`] on 4-lane registers: the lanes in two halves (eight
/// accumulators each, within AVX2's sixteen registers).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn step_avx2(a: &Soa, x: &[Lanes], b: &Soa, w: &[Lanes], y: &mut [Lanes]) {
    use std::arch::x86_64::*;
    for r0 in (0..a.rows).step_by(ROW_BLOCK) {
        let end = a.rows.min(r0 + ROW_BLOCK);
        for half in [0, 4] {
            let mut acc = [_mm256_setzero_pd(); ROW_BLOCK];
            for (m, v) in [(a, x), (b, w)] {
                for (j, vj) in v[..m.cols].iter().enumerate() {
                    let col = &m.data[j * m.stride + r0..j * m.stride + r0 + ROW_BLOCK];
                    // SAFETY: lanes half..half + 4 of an 8-lane `Lanes`.
                    let vj = unsafe { _mm256_loadu_pd(vj.as_ptr().add(half)) };
                    for (acc_r, col_r) in acc.iter_mut().zip(col) {
                        // SAFETY: as above.
                        *acc_r = _mm256_fmadd_pd(unsafe { _mm256_loadu_pd(col_r.as_ptr().add(half)) }, vj, *acc_r);
                    }
                }
            }
            for (y_r, acc_r) in y[r0..end].iter_mut().zip(&acc) {
                // SAFETY: as above.
                unsafe { _mm256_storeu_pd(y_r.as_mut_ptr().add(half), *acc_r) };
            }
        }
    }
}

/// The step kernel this CPU runs best: 8-lane registers, 4-lane with FMA,
/// or portable code.
fn kernel() -> fn(&Soa, &[Lanes], &Soa, &[Lanes], &mut [Lanes]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has AVX-512F and FMA (checked just above).
            return |a, x, b, w, y| unsafe { step_avx512(a, x, b, w, y) };
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has AVX2 and FMA (checked just above).
            return |a, x, b, w, y| unsafe { step_avx2(a, x, b, w, y) };
        }
    }
    step_portable
}

/// One lane's law and log: `-K` for the commands, its recorder.
struct Lane {
    minus_k: ColMajor,
    rec: Recorder,
    failed: Option<Error>,
}

/// Simulates up to [`LEAN_LANES`] runs (each with `BatchRun::limits`
/// inactive, on a plant with the full car's input layout and run 0's
/// numbers of commands and road inputs: the caller checks every run)
/// recording the outputs `rows`.
pub(super) fn lean_lanes(runs: &[BatchRun<'_>], settings: &SimSettings, rows: &[usize]) -> Vec<Result<SimResult>> {
    debug_assert!(!runs.is_empty() && runs.len() <= LEAN_LANES);
    let plant0 = runs[0].plant;
    let (nx, nc) = (plant0.sys.nx(), plant0.n_commands());
    let road_cols = plant0.road_columns();
    let nw = road_cols.len();
    let dt = settings.dt_s;
    let steps = settings.steps();
    // Each lane's folded step; a lane whose discretisation fails, and the
    // padding lanes past the runs (`SoaMat::new` leaves them zero), step
    // zeros (and so never diverge).
    let (mut acls, mut bws) = (Vec::with_capacity(runs.len()), Vec::with_capacity(runs.len()));
    let mut lanes: Vec<Lane> = Vec::with_capacity(runs.len());
    for r in runs {
        let (acl, bw, failed) = match c2d_state(&r.plant.sys, dt) {
            Ok((ad, bd)) => {
                let bu = Mat::from_fn(nx, nc, |i, j| bd[(i, r.plant.command_inputs[j])]);
                let bw = Mat::from_fn(nx, nw, |i, j| bd[(i, road_cols[j])]);
                (&ad - &bu * r.gain, bw, None)
            }
            Err(e) => (Mat::zeros(nx, nx), Mat::zeros(nx, nw), Some(e)),
        };
        acls.push(acl);
        bws.push(bw);
        let rec = Recorder::new(&r.plant.sys, rows, nc, steps + 1);
        lanes.push(Lane { minus_k: ColMajor::from_faer((-r.gain).as_ref()), rec, failed });
    }
    let (mut acl, mut bw) = (Soa::new(&acls, 1.0), Soa::new(&bws, 1.0));
    let step = kernel();
    let path = Path::detect();
    let mut blocks: Vec<RoadBlock> = runs.iter().map(|_| RoadBlock::new(true)).collect();
    // A block's states (`xs[k * nx + j]`: state j of sample k over the
    // lanes, the last row starting the next block), its midpoint road
    // values, and the states of every lane source-major for the logs.
    let mut xs = vec![[0.0; LEAN_LANES]; (CHUNK + 1) * nx];
    let mut w = vec![[0.0; LEAN_LANES]; CHUNK * nw];
    let mut by_lane = vec![0.0; LEAN_LANES * nx * CHUNK];
    let mut w_road = [0.0; 8];
    for k0 in (0..=steps).step_by(CHUNK) {
        // (every lane's block has the same samples and steps)
        let (mut n, mut stepped) = (0, 0);
        for (l, ((run, block), lane)) in runs.iter().zip(blocks.iter_mut()).zip(&lanes).enumerate() {
            n = block.sample(run.road, k0, steps, dt);
            stepped = RoadBlock::stepped(k0, n, steps);
            // (A failed lane steps zeros: zero matrices, states and road.)
            if lane.failed.is_some() {
                continue;
            }
            for i in 0..stepped {
                let v = canonical_road_values(&block.heights[2 * i + 1], &block.rates[2 * i + 1], nw, &mut w_road);
                for (j, vj) in v.iter().enumerate() {
                    w[i * nw + j][l] = *vj;
                }
            }
        }
        for i in 0..stepped {
            let (done, next) = xs.split_at_mut((i + 1) * nx);
            let next = &mut next[..nx];
            step(&acl, &done[i * nx..], &bw, &w[i * nw..(i + 1) * nw], next);
            if !slice_all_within(next.as_flattened(), DIVERGENCE_LIMIT) {
                // (Only a live lane can get here: a failed or padding lane
                // steps exact zeros.)
                for (l, lane) in lanes.iter_mut().enumerate() {
                    let x: Vec<f64> = next.iter().map(|v| v[l]).collect();
                    if lane.failed.is_none() && !slice_all_within(&x, DIVERGENCE_LIMIT) {
                        lane.failed = Some(diverged(blocks[l].times[2 * i] + dt, &runs[l].plant.sys.state_names, &x));
                        // From here on the lane steps zeros.
                        for m in [&mut acl, &mut bw] {
                            m.data.iter_mut().for_each(|v| v[l] = 0.0);
                        }
                        next.iter_mut().chain(w.iter_mut()).for_each(|v| v[l] = 0.0);
                    }
                }
            }
        }
        // Each state's block across the lanes, transposed to the lanes'
        // source-major chunks at once.
        let flat = xs.as_flattened();
        for j in 0..nx {
            transpose(&flat[j * LEAN_LANES..], nx * LEAN_LANES, n, LEAN_LANES, &mut by_lane[j * CHUNK..], nx * CHUNK, path);
        }
        for ((l, lane), block) in lanes.iter_mut().enumerate().zip(&blocks) {
            if lane.failed.is_none() {
                lane.rec.chunk_states_mut().copy_from_slice(&by_lane[l * nx * CHUNK..(l + 1) * nx * CHUNK]);
                lane.rec.record_states(n, &block.times, &block.heights, &block.rates, 2, &lane.minus_k);
            }
        }
        xs.copy_within(n * nx..(n + 1) * nx, 0);
    }
    lanes
        .into_iter()
        .zip(runs)
        .map(|(lane, run)| match lane.failed {
            Some(e) => Err(e),
            None => Ok(lane.rec.finish(run.plant.command_names(), dt, 0)),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every step kernel this CPU runs against the definition, lane by
    /// lane (the FMA kernels to rounding, each other bit for bit: the same
    /// fused operations in the same order), for row counts below, at and
    /// past whole register blocks; rows past `a.rows` of `y` untouched.
    #[test]
    fn every_step_kernel_is_the_product_lane_by_lane() {
        let value = |seed: usize| ((seed * 7919 % 1009) as f64 - 504.0) / 97.0;
        let mut kernels: Vec<(&str, fn(&Soa, &[Lanes], &Soa, &[Lanes], &mut [Lanes]))> = vec![("portable", step_portable)];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                kernels.push(("avx2", |a, x, b, w, y| unsafe { step_avx2(a, x, b, w, y) }));
            }
            if std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma") {
                kernels.push(("avx512", |a, x, b, w, y| unsafe { step_avx512(a, x, b, w, y) }));
            }
        }
        for (n, m) in [(14, 4), (22, 8), (3, 1), (8, 4), (17, 0)] {
            let mats = |rows: usize, cols: usize, salt: usize| -> Vec<Mat<f64>> {
                (0..LEAN_LANES).map(|l| Mat::from_fn(rows, cols, |i, j| value(salt + 131 * l + 17 * i + 3 * j))).collect()
            };
            let (am, bm) = (mats(n, n, 1), mats(n, m, 5));
            let (a, b) = (Soa::new(&am, 1.0), Soa::new(&bm, 1.0));
            let x: Vec<Lanes> = (0..n).map(|j| std::array::from_fn(|l| value(11 * j + l + 2))).collect();
            let w: Vec<Lanes> = (0..m).map(|j| std::array::from_fn(|l| value(13 * j + l + 9))).collect();
            let mut got = Vec::new();
            for (name, k) in &kernels {
                let mut y = vec![[f64::NAN; LEAN_LANES]; n + 3];
                k(&a, &x, &b, &w, &mut y[..n]);
                for l in 0..LEAN_LANES {
                    for i in 0..n {
                        let want: f64 = (0..n).map(|j| am[l][(i, j)] * x[j][l]).sum::<f64>() + (0..m).map(|j| bm[l][(i, j)] * w[j][l]).sum::<f64>();
                        let scale: f64 = (0..n).map(|j| (am[l][(i, j)] * x[j][l]).abs()).sum::<f64>() + (0..m).map(|j| (bm[l][(i, j)] * w[j][l]).abs()).sum::<f64>();
                        assert!((y[i][l] - want).abs() <= 1e-14 * scale, "{name} n {n} m {m} lane {l} row {i}: {} vs {want}", y[i][l]);
                    }
                }
                assert!(y[n..].iter().flatten().all(|v| v.is_nan()), "{name}: wrote past the rows");
                got.push((name, y));
            }
            for pair in got.windows(2).filter(|p| *p[0].0 != "portable") {
                let bits = |y: &[Lanes]| y.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&pair[0].1), bits(&pair[1].1), "{} vs {}", pair[0].0, pair[1].0);
            }
        }
    }
}
