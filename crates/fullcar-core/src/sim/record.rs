//! The log of a run: sample times, applied commands, road heights and the
//! recorded plant outputs (all of them unless the settings select some; formed in blocks of samples from the states and inputs,
//! see `lti::OutputBlocks`; no per-step output product, no log of the
//! states).

use super::result::SimResult;
use crate::lti::{select_rows, OutputBlocks, StateSpace};

/// Collects one run's log.
pub(crate) struct Recorder {
    blocks: OutputBlocks,
    output_names: Vec<String>,
    time_s: Vec<f64>,
    outputs: Vec<Vec<f64>>,
    commands: Vec<Vec<f64>>,
    road: [Vec<f64>; 4],
}

impl Recorder {
    /// A recorder for `samples` samples of the outputs `rows` of `sys`
    /// (see [`SimSettings::output_rows`](super::SimSettings::output_rows))
    /// with `n_commands` commands.
    pub fn new(sys: &StateSpace, rows: &[usize], n_commands: usize, samples: usize) -> Self {
        let series = |count: usize| -> Vec<Vec<f64>> { (0..count).map(|_| Vec::with_capacity(samples)).collect() };
        let (c, d) = (select_rows(sys.c.as_ref(), rows), select_rows(sys.d.as_ref(), rows));
        Self {
            blocks: OutputBlocks::new(c.as_ref(), d.as_ref()),
            output_names: rows.iter().map(|&i| sys.output_names[i].clone()).collect(),
            time_s: Vec::with_capacity(samples),
            outputs: series(rows.len()),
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
        for (series, v) in self.commands.iter_mut().zip(u) {
            series.push(*v);
        }
        for (series, v) in self.road.iter_mut().zip(h) {
            series.push(*v);
        }
        self.blocks.push(x, w, &mut self.outputs);
    }

    /// The finished log.
    pub fn finish(mut self, command_names: Vec<String>, dt_s: f64, clipped_commands: usize) -> SimResult {
        self.blocks.flush(&mut self.outputs);
        SimResult {
            dt_s,
            time_s: self.time_s,
            output_names: self.output_names,
            outputs: self.outputs,
            command_names,
            commands: self.commands,
            road: self.road,
            clipped_commands,
        }
    }
}
