//! The log of a run: sample times, applied commands, road heights and every
//! plant output.
//!
//! The outputs `y = C x + D w` are not formed per step (a 49 x 22
//! matrix-vector product at every sample): the states and inputs of the
//! last [`BLOCK`] samples are kept in a small source-major buffer that stays
//! in L1, and each output's series is extended a block at a time by the
//! nonzero terms of its rows of `C` and `D` (most outputs have one to four).
//! The inner loops run along time, so they vectorise, and nothing of the
//! run's length is stored besides the result itself.
//!
//! Each output sample is `sum_j c_ij x_j + sum_j d_ij w_j` accumulated from
//! zero in that order (ascending `j`, states first), skipping zero
//! coefficients: the same value on every target.

use super::result::SimResult;
use crate::lti::StateSpace;

/// Samples per block of the output formation.
const BLOCK: usize = 256;

/// Collects one run's log; see the module docs.
pub(crate) struct Recorder {
    /// Per output, its terms `(source, coefficient)`; source `j < nx` is
    /// state `j`, `nx + j` input `j`.
    terms: Vec<Vec<(usize, f64)>>,
    /// States and inputs of the current block, `sources[s * BLOCK + k]`.
    sources: Vec<f64>,
    fill: usize,
    time_s: Vec<f64>,
    outputs: Vec<Vec<f64>>,
    commands: Vec<Vec<f64>>,
    road: [Vec<f64>; 4],
}

impl Recorder {
    /// A recorder for `samples` samples of `sys` with `n_commands` commands.
    pub fn new(sys: &StateSpace, n_commands: usize, samples: usize) -> Self {
        let (nx, nw, ny) = (sys.nx(), sys.nu(), sys.ny());
        let terms = (0..ny)
            .map(|i| {
                let states = (0..nx).map(|j| (j, sys.c[(i, j)]));
                let inputs = (0..nw).map(|j| (nx + j, sys.d[(i, j)]));
                states.chain(inputs).filter(|&(_, a)| a != 0.0).collect()
            })
            .collect();
        let series = |count: usize| -> Vec<Vec<f64>> { (0..count).map(|_| Vec::with_capacity(samples)).collect() };
        Self {
            terms,
            sources: vec![0.0; (nx + nw) * BLOCK],
            fill: 0,
            time_s: Vec::with_capacity(samples),
            outputs: series(ny),
            commands: series(n_commands),
            road: std::array::from_fn(|_| Vec::with_capacity(samples)),
        }
    }

    /// Records the sample at `t_s`: state `x`, full input `w` (commands
    /// applied), commands `u`, road heights `h`.
    #[inline]
    pub fn record(&mut self, t_s: f64, x: &[f64], w: &[f64], u: &[f64], h: &[f64; 4]) {
        self.record_with(t_s, x.iter().copied(), w, u, h);
    }

    /// Records lane `lane` of a structure-of-arrays state (see [`record`](Self::record)).
    #[inline]
    pub fn record_lane<const L: usize>(&mut self, t_s: f64, x: &[[f64; L]], lane: usize, w: &[f64], u: &[f64], h: &[f64; 4]) {
        self.record_with(t_s, x.iter().map(|v| v[lane]), w, u, h);
    }

    #[inline(always)]
    fn record_with(&mut self, t_s: f64, x: impl Iterator<Item = f64>, w: &[f64], u: &[f64], h: &[f64; 4]) {
        self.time_s.push(t_s);
        let k = self.fill;
        for (j, v) in x.chain(w.iter().copied()).enumerate() {
            self.sources[j * BLOCK + k] = v;
        }
        for (series, v) in self.commands.iter_mut().zip(u) {
            series.push(*v);
        }
        for (series, v) in self.road.iter_mut().zip(h) {
            series.push(*v);
        }
        self.fill += 1;
        if self.fill == BLOCK {
            self.flush();
        }
    }

    /// Appends the outputs of the buffered block.
    fn flush(&mut self) {
        let n = self.fill;
        for (terms, series) in self.terms.iter().zip(self.outputs.iter_mut()) {
            let start = series.len();
            series.resize(start + n, 0.0);
            let acc = &mut series[start..];
            for &(s, a) in terms {
                for (y, v) in acc.iter_mut().zip(&self.sources[s * BLOCK..s * BLOCK + n]) {
                    *y += a * v;
                }
            }
        }
        self.fill = 0;
    }

    /// The finished log.
    pub fn finish(mut self, sys: &StateSpace, command_names: Vec<String>, dt_s: f64, clipped_commands: usize) -> SimResult {
        self.flush();
        SimResult {
            dt_s,
            time_s: self.time_s,
            output_names: sys.output_names.clone(),
            outputs: self.outputs,
            command_names,
            commands: self.commands,
            road: self.road,
            clipped_commands,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    #[test]
    fn outputs_are_c_x_plus_d_w_across_blocks() {
        let (nx, nw, ny) = (3, 2, 4);
        let c = Mat::from_fn(ny, nx, |i, j| if (i + j) % 2 == 0 { (i as f64) - 0.5 * j as f64 } else { 0.0 });
        let d = Mat::from_fn(ny, nw, |i, j| if i == j { 2.0 } else { 0.0 });
        let sys = StateSpace::new(Mat::identity(nx, nx), Mat::zeros(nx, nw), c.clone(), d.clone()).unwrap();
        let samples = 2 * BLOCK + 7;
        let mut rec = Recorder::new(&sys, 1, samples);
        let xs: Vec<[f64; 3]> = (0..samples).map(|k| [k as f64, (k as f64).sin(), 1.0 / (1.0 + k as f64)]).collect();
        let ws: Vec<[f64; 2]> = (0..samples).map(|k| [(k % 5) as f64, -(k as f64).sqrt()]).collect();
        for k in 0..samples {
            rec.record(k as f64, &xs[k], &ws[k], &[k as f64 * 10.0], &[0.0, 1.0, 2.0, k as f64]);
        }
        let r = rec.finish(&sys, vec!["u".into()], 1.0, 0);
        assert_eq!(r.time_s.len(), samples);
        for i in 0..ny {
            assert_eq!(r.outputs[i].len(), samples);
            for k in 0..samples {
                let want: f64 = (0..nx).map(|j| c[(i, j)] * xs[k][j]).sum::<f64>() + (0..nw).map(|j| d[(i, j)] * ws[k][j]).sum::<f64>();
                assert!((r.outputs[i][k] - want).abs() <= 1e-12 * (1.0 + want.abs()), "y{i}[{k}] = {} want {want}", r.outputs[i][k]);
            }
        }
        assert_eq!(r.commands[0][samples - 1], (samples - 1) as f64 * 10.0);
        assert_eq!(r.road[3][samples - 1], (samples - 1) as f64);
    }
}
