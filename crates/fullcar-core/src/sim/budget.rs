//! The memory a run needs, estimated before it starts, and its budget.

use super::settings::SimSettings;
use crate::error::{format_value, Error, Result};
use crate::limits::{MAX_RUN_BYTES, MAX_WEIGHTING_FFT_LEN};
use crate::metrics::padded_fft_len;

/// Bytes of the MCAP log per logged sample and recorded series, and per
/// logged sample besides the series (transforms, scene). Measured: a 10 s
/// full-car run logged at 1000 Hz (49 outputs) writes 8.5 MB, 850 bytes a
/// logged sample; these give about 1.5 times that, a margin for the
/// buffers while the file is assembled in memory.
const LOG_BYTES_PER_SERIES: u64 = 16;
const LOG_BYTES_PER_SAMPLE: u64 = 256;

/// What a run will hold in memory, estimated from its settings before it
/// starts: the recorded series at every step (time, outputs, commands, four
/// road heights) and the buffers of the ISO 2631 weighting FFT of a
/// recorded acceleration; [`with_log`](Self::with_log) adds the MCAP log at
/// the log rate. (How close the estimate comes to a run's resident
/// memory: BENCHMARKS.md, Known effects.)
///
/// ```
/// use fullcar_core::sim::{RunEstimate, SimSettings};
/// let s = SimSettings { duration_s: 50_000.0, ..SimSettings::default() };
/// let e = RunEstimate::new(&s, 40, 4, true);
/// assert_eq!(e.samples, 50_000_001);
/// let msg = e.check().unwrap_err().to_string();
/// assert!(msg.contains("GiB") && msg.contains("4 GiB"), "{msg}");
/// assert!(RunEstimate::new(&SimSettings::default(), 40, 4, true).check().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEstimate {
    /// Samples of every series (`steps + 1`).
    pub samples: usize,
    /// Series recorded at every step.
    pub series: usize,
    /// Points of the weighting FFT of one recorded acceleration (0: none recorded).
    pub fft_points: f64,
    /// Estimated peak memory, bytes (without the log unless [`with_log`](Self::with_log)).
    pub bytes: f64,
    /// Estimated size of the MCAP log, bytes (0 once added by [`with_log`](Self::with_log)).
    pub log_bytes: f64,
    /// The step and the duration, s (for the messages).
    dt_s: f64,
    duration_s: f64,
}

impl RunEstimate {
    /// The estimate of a run with `settings` recording `outputs` outputs and
    /// `commands` commands; `weighted`: a recorded output gets an ISO 2631
    /// weighting in the summary (an acceleration).
    pub fn new(settings: &SimSettings, outputs: usize, commands: usize, weighted: bool) -> Self {
        let samples = settings.steps().saturating_add(1);
        let series = 1 + outputs + commands + 4;
        let n = samples as f64;
        let record = n * series as f64 * 8.0;
        let fs_hz = 1.0 / settings.dt_s;
        let fft_points = if weighted { padded_fft_len(samples, fs_hz) } else { 0.0 };
        // The real FFT's signal buffer, its half spectrum and the weights
        // of every bin (complex): 8 + 8 + 8 bytes a point.
        let fft = 24.0 * fft_points;
        let logged = settings.duration_s * settings.log_rate_hz + 1.0;
        let log = logged * (LOG_BYTES_PER_SAMPLE + LOG_BYTES_PER_SERIES * series as u64) as f64;
        Self { samples, series, fft_points, bytes: record + fft, log_bytes: log, dt_s: settings.dt_s, duration_s: settings.duration_s }
    }

    /// The estimate with the MCAP log of the run added (it is assembled
    /// in memory before it is written).
    pub fn with_log(mut self) -> Self {
        self.bytes += self.log_bytes;
        self.log_bytes = 0.0;
        self
    }

    /// The estimate of a run of `settings` recording the outputs `rows` of
    /// `output_names` with `commands` commands.
    pub fn for_outputs(settings: &SimSettings, output_names: &[String], rows: &[usize], commands: usize) -> Self {
        let weighted = rows.iter().any(|&i| output_names.get(i).is_some_and(|n| crate::metrics::is_weighted(n)));
        Self::new(settings, rows.len(), commands, weighted)
    }

    /// Refuses a run above [`MAX_RUN_BYTES`] (the message gives the
    /// estimate) or whose weighting FFT exceeds [`MAX_WEIGHTING_FFT_LEN`].
    pub fn check(&self) -> Result<()> {
        const GIB: f64 = (1u64 << 30) as f64;
        if self.bytes > MAX_RUN_BYTES as f64 {
            return Err(Error::InvalidParameter {
                field: "sim.duration_s".into(),
                rule: format!(
                    "with sim.dt_s = {} gives {} samples of {} series, about {:.1} GiB; a run may use at most {} GiB \
                     (shorten the run, use a larger sim.dt_s or a lower sim.log_rate_hz, or record fewer sim.outputs)",
                    format_value(self.dt_s),
                    self.samples,
                    self.series,
                    self.bytes / GIB,
                    MAX_RUN_BYTES >> 30
                ),
                value: format_value(self.duration_s),
            });
        }
        if self.fft_points > MAX_WEIGHTING_FFT_LEN as f64 {
            return Err(Error::InvalidParameter {
                field: "sim.duration_s".into(),
                rule: format!(
                    "with sim.dt_s = {} gives {} samples; the ISO 2631 weighting of a recorded acceleration \
                     needs {} FFT points with its settling pad, at most {MAX_WEIGHTING_FFT_LEN} \
                     (shorten the run, use a larger sim.dt_s, or leave accelerations out of sim.outputs)",
                    format_value(self.dt_s),
                    self.samples,
                    self.fft_points
                ),
                value: format_value(self.duration_s),
            });
        }
        Ok(())
    }
}
