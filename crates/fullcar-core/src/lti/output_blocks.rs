//! Outputs `y = C x + D w` of a long time series, formed a block of
//! samples at a time.
//!
//! Forming `y` per sample is a `ny x (nx + nw)` matrix-vector product per
//! step. Instead the states and inputs of the last [`BLOCK`] samples are
//! kept in two small buffers (sample-major as pushed, and source-major for
//! the sources some output uses; together up to 90 KB for the car's 22
//! sources, so in L1/L2), and each output's
//! series is extended a block at a time by the nonzero terms of its rows of
//! `C` and `D` (for the car's outputs one to four terms each). The inner
//! loops run along time, so they vectorise; nothing of the run's length is
//! stored besides the result.
//!
//! Each sample is `sum_j c_ij x_j + sum_j d_ij w_j` accumulated from zero in
//! that order (ascending `j`, states first), skipping zero coefficients:
//! the same value on every target.

use super::kernel::axpy::axpy;
use faer::MatRef;

/// Samples per block.
pub(crate) const BLOCK: usize = 256;

/// Where a block of an output's series goes.
pub(crate) trait OutputSink {
    /// Stores `values` as samples `start..start + values.len()` of output `i`.
    fn write(&mut self, i: usize, start: usize, values: &[f64]);
}

/// One series per output, extended block by block.
impl OutputSink for Vec<Vec<f64>> {
    fn write(&mut self, i: usize, _start: usize, values: &[f64]) {
        self[i].extend_from_slice(values);
    }
}

/// Row-major `ny x cols` storage (output `i` at `data[i * cols..]`).
pub(crate) struct Rows<'a> {
    pub data: &'a mut [f64],
    pub cols: usize,
}

impl OutputSink for Rows<'_> {
    fn write(&mut self, i: usize, start: usize, values: &[f64]) {
        let at = i * self.cols + start;
        self.data[at..at + values.len()].copy_from_slice(values);
    }
}

/// A `ny x samples` matrix (one column per sample).
pub(crate) struct Cols<'a>(pub faer::MatMut<'a, f64>);

impl OutputSink for Cols<'_> {
    fn write(&mut self, i: usize, start: usize, values: &[f64]) {
        for (k, v) in values.iter().enumerate() {
            self.0[(i, start + k)] = *v;
        }
    }
}

/// The block buffer of sources (states then inputs) and the output terms.
pub(crate) struct OutputBlocks {
    /// Per output, its terms `(slot, coefficient)`: the slot of a used
    /// source in `sources`.
    terms: Vec<Vec<(usize, f64)>>,
    /// The states some term uses, ascending (slots `0..`).
    used_states: Vec<usize>,
    /// The inputs some term uses, ascending (the slots after the states).
    used_inputs: Vec<usize>,
    nx: usize,
    nw: usize,
    /// The current block as pushed, sample-major: sample `k` is
    /// `staged[k * (nx + nw)..]`, its state then its input (two copies per
    /// sample).
    staged: Vec<f64>,
    /// The used sources of the block, source-major (`sources[slot * BLOCK +
    /// k]`), transposed from `staged` at a flush: the layout the output
    /// sums run along.
    sources: Vec<f64>,
    fill: usize,
    flushed: usize,
    /// One output's block.
    acc: Vec<f64>,
}

impl OutputBlocks {
    /// Blocks for `y = C x + D w`.
    pub fn new(c: MatRef<'_, f64>, d: MatRef<'_, f64>) -> Self {
        let (nx, nw) = (c.ncols(), d.ncols());
        // Source `j < nx` is state `j`, `nx + j` input `j`.
        let terms: Vec<Vec<(usize, f64)>> = (0..c.nrows())
            .map(|i| {
                let states = (0..nx).map(|j| (j, c[(i, j)]));
                let inputs = (0..nw).map(|j| (nx + j, d[(i, j)]));
                states.chain(inputs).filter(|&(_, a)| a != 0.0).collect()
            })
            .collect();
        let mut used = vec![false; nx + nw];
        for &(j, _) in terms.iter().flatten() {
            used[j] = true;
        }
        let used_states: Vec<usize> = (0..nx).filter(|&j| used[j]).collect();
        let used_inputs: Vec<usize> = (0..nw).filter(|&j| used[nx + j]).collect();
        let slot_of = |j: usize| -> usize {
            let (list, at) = if j < nx { (&used_states, j) } else { (&used_inputs, j - nx) };
            let pos = list.partition_point(|&u| u < at);
            if j < nx { pos } else { used_states.len() + pos }
        };
        let terms = terms.into_iter().map(|t| t.into_iter().map(|(j, a)| (slot_of(j), a)).collect()).collect();
        let slots = used_states.len() + used_inputs.len();
        Self {
            terms,
            used_states,
            used_inputs,
            nx,
            nw,
            staged: vec![0.0; (nx + nw) * BLOCK],
            sources: vec![0.0; slots * BLOCK],
            fill: 0,
            flushed: 0,
            acc: vec![0.0; BLOCK],
        }
    }

    /// Adds the sample with state `x` and input `w` (their first `nx`,
    /// `nw` entries); a full block is written to `sink`.
    #[inline(always)]
    pub fn push(&mut self, x: &[f64], w: &[f64], sink: &mut impl OutputSink) {
        let (nx, width) = (self.nx, self.nx + self.nw);
        let row = &mut self.staged[self.fill * width..(self.fill + 1) * width];
        row[..nx].copy_from_slice(&x[..nx]);
        row[nx..].copy_from_slice(&w[..width - nx]);
        self.fill += 1;
        if self.fill == BLOCK {
            self.flush(sink);
        }
    }

    /// Writes the buffered samples' outputs to `sink`.
    pub fn flush(&mut self, sink: &mut impl OutputSink) {
        let n = self.fill;
        if n == 0 {
            return;
        }
        // Only the sources some output uses, each into its own row.
        let width = self.nx + self.nw;
        let used = self.used_states.iter().copied().chain(self.used_inputs.iter().map(|&j| self.nx + j));
        for (slot, j) in used.enumerate() {
            let dst = &mut self.sources[slot * BLOCK..slot * BLOCK + n];
            for (d, row) in dst.iter_mut().zip(self.staged.chunks_exact(width)) {
                *d = row[j];
            }
        }
        let sources = &self.sources;
        write_outputs(&self.terms, |slot| &sources[slot * BLOCK..slot * BLOCK + n], &mut self.acc[..n], self.flushed, sink);
        self.flushed += n;
        self.fill = 0;
    }

    /// Writes the outputs of `n <= BLOCK` samples given source-major:
    /// `source(j)` holds the `n` values of state `j` (`j < nx`) or of input
    /// `j - nx`; only the sources some output uses are asked for. The same
    /// sums as [`push`](Self::push) and [`flush`](Self::flush) (the same
    /// bits). No sample may be staged by `push` (the caller uses one way or
    /// the other for a run).
    pub fn write_samples<'s>(&mut self, n: usize, source: impl Fn(usize) -> &'s [f64], sink: &mut impl OutputSink) {
        debug_assert!(self.fill == 0 && n <= BLOCK, "write_samples after push, or more than a block");
        let nx = self.nx;
        let (states, inputs) = (&self.used_states, &self.used_inputs);
        // The source of a slot, read in place (no copy into `sources`).
        let row = |slot: usize| match states.get(slot) {
            Some(&j) => &source(j)[..n],
            None => &source(nx + inputs[slot - states.len()])[..n],
        };
        write_outputs(&self.terms, row, &mut self.acc[..n], self.flushed, sink);
        self.flushed += n;
    }
}

/// Every output's samples `start..start + acc.len()` into `sink`: its terms
/// summed from zero in their order (ascending sources, states first) over
/// the sources' values `row(slot)`, `acc` the scratch of one output.
fn write_outputs<'r>(terms: &[Vec<(usize, f64)>], row: impl Fn(usize) -> &'r [f64], acc: &mut [f64], start: usize, sink: &mut impl OutputSink) {
    for (i, terms) in terms.iter().enumerate() {
        acc.fill(0.0);
        for &(slot, a) in terms {
            axpy(a, row(slot), acc);
        }
        sink.write(i, start, acc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    #[test]
    fn unused_sources_are_not_kept_and_the_rest_stay_in_place() {
        // State 1 and input 0 appear in no output; state 3 and input 2 only in the last one.
        let c = Mat::from_fn(3, 4, |i, j| match (i, j) {
            (_, 1) => 0.0,
            (2, 3) => -4.0,
            (_, 3) => 0.0,
            _ => 1.0 + (i * 4 + j) as f64,
        });
        let d = Mat::from_fn(3, 3, |i, j| if j == 1 || (i, j) == (2, 2) { 0.5 + i as f64 } else { 0.0 });
        let mut blocks = OutputBlocks::new(c.as_ref(), d.as_ref());
        assert_eq!((blocks.used_states.clone(), blocks.used_inputs.clone()), (vec![0, 2, 3], vec![1, 2]));
        assert_eq!(blocks.sources.len(), 5 * BLOCK);
        let samples = BLOCK + 3;
        let x = |k: usize, j: usize| (k * 10 + j) as f64 * 0.1 - 3.0;
        let w = |k: usize| [f64::NAN, (k as f64).cos(), k as f64 * 0.01];
        let mut series = vec![Vec::new(); 3];
        for k in 0..samples {
            let xk: Vec<f64> = (0..4).map(|j| if j == 1 { f64::NAN } else { x(k, j) }).collect();
            blocks.push(&xk, &w(k), &mut series);
        }
        blocks.flush(&mut series);
        for (i, s) in series.iter().enumerate() {
            assert_eq!(s.len(), samples);
            for (k, &got) in s.iter().enumerate() {
                let want = (0..4).map(|j| if c[(i, j)] != 0.0 { c[(i, j)] * x(k, j) } else { 0.0 }).sum::<f64>()
                    + (1..3).map(|j| d[(i, j)] * w(k)[j]).sum::<f64>();
                assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()), "y{i}[{k}] = {got} want {want}");
            }
        }
    }

    #[test]
    fn every_sink_gets_c_x_plus_d_w_across_blocks() {
        let (nx, nw, ny) = (3, 2, 4);
        let c = Mat::from_fn(ny, nx, |i, j| if (i + j) % 2 == 0 { (i as f64) - 0.5 * j as f64 } else { 0.0 });
        let d = Mat::from_fn(ny, nw, |i, j| if i == j { 2.0 } else { 0.0 });
        let samples = 2 * BLOCK + 7;
        let xs: Vec<[f64; 3]> = (0..samples).map(|k| [k as f64, (k as f64).sin(), 1.0 / (1.0 + k as f64)]).collect();
        let ws: Vec<[f64; 2]> = (0..samples).map(|k| [(k % 5) as f64, -(k as f64).sqrt()]).collect();
        let (mut series, mut data) = (vec![Vec::new(); ny], vec![0.0; ny * samples]);
        let mut mat = Mat::<f64>::zeros(ny, samples);
        let new = || OutputBlocks::new(c.as_ref(), d.as_ref());
        let (mut a, mut b, mut m) = (new(), new(), new());
        let mut rows = Rows { data: &mut data, cols: samples };
        let mut cols = Cols(mat.as_mut());
        for k in 0..samples {
            a.push(&xs[k], &ws[k], &mut series);
            b.push(&xs[k], &ws[k], &mut rows);
            m.push(&xs[k], &ws[k], &mut cols);
        }
        a.flush(&mut series);
        b.flush(&mut rows);
        m.flush(&mut cols);
        for i in 0..ny {
            assert_eq!(series[i].len(), samples);
            assert_eq!(series[i][..], data[i * samples..(i + 1) * samples]);
            assert!((0..samples).all(|k| mat[(i, k)] == series[i][k]));
            for k in 0..samples {
                let want: f64 = (0..nx).map(|j| c[(i, j)] * xs[k][j]).sum::<f64>() + (0..nw).map(|j| d[(i, j)] * ws[k][j]).sum::<f64>();
                assert!((series[i][k] - want).abs() <= 1e-12 * (1.0 + want.abs()), "y{i}[{k}] = {} want {want}", series[i][k]);
            }
        }
    }

    /// Samples written source-major in chunks of uneven length give the
    /// same series, bit for bit, as the same samples pushed one by one.
    #[test]
    fn source_major_chunks_give_the_pushed_bits() {
        let (nx, nw, ny) = (5, 3, 4);
        let c = Mat::from_fn(ny, nx, |i, j| if (i * 3 + j) % 4 != 1 { 0.3 * i as f64 - 0.7 * j as f64 + 0.1 } else { 0.0 });
        let d = Mat::from_fn(ny, nw, |i, j| if j == i % nw { 1.5 - j as f64 } else { 0.0 });
        let samples = 2 * BLOCK + 11;
        let src = |j: usize, k: usize| ((j * 131 + k * 17) as f64 * 0.013).sin() * (1.0 + j as f64);
        let mut pushed = OutputBlocks::new(c.as_ref(), d.as_ref());
        let mut want = vec![Vec::new(); ny];
        for k in 0..samples {
            let x: Vec<f64> = (0..nx).map(|j| src(j, k)).collect();
            let w: Vec<f64> = (0..nw).map(|j| src(nx + j, k)).collect();
            pushed.push(&x, &w, &mut want);
        }
        pushed.flush(&mut want);
        let mut chunked = OutputBlocks::new(c.as_ref(), d.as_ref());
        let mut got = vec![Vec::new(); ny];
        let mut k0 = 0;
        for n in [1, 64, BLOCK, 3].into_iter().cycle() {
            let n = n.min(samples - k0);
            if n == 0 {
                break;
            }
            let rows: Vec<Vec<f64>> = (0..nx + nw).map(|j| (k0..k0 + n).map(|k| src(j, k)).collect()).collect();
            chunked.write_samples(n, |j| &rows[j], &mut got);
            k0 += n;
        }
        chunked.flush(&mut got);
        assert_eq!(got.len(), ny);
        for i in 0..ny {
            assert_eq!(got[i].len(), samples);
            assert!(got[i].iter().zip(&want[i]).all(|(a, b)| a.to_bits() == b.to_bits()), "output {i}");
        }
    }
}
