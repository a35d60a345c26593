//! Measured road profiles from CSV files.

use super::profile::{Grid, Track, TrackPair};
use crate::error::{Error, Result};
use std::path::Path;

/// The header a road CSV file must start with.
pub const ROAD_CSV_HEADER: &str = "distance_m,left_m,right_m";

/// A measured two-track road profile: heights of the left and right wheel
/// tracks (m) at strictly increasing distances (m).
///
/// The CSV format is a header line `distance_m,left_m,right_m` followed by
/// at least two rows of three numbers. Blank lines and lines starting with
/// `#` are skipped (they still count for line numbers); spaces around
/// fields are allowed.
///
/// ```
/// use fullcar_core::road::MeasuredProfile;
/// let p = MeasuredProfile::parse_csv("distance_m,left_m,right_m\n0,0,0\n1,0.01,0.02\n", "road.csv").unwrap();
/// assert_eq!(p.distance_m, vec![0.0, 1.0]);
/// assert_eq!(p.right_m[1], 0.02);
/// let e = MeasuredProfile::parse_csv("distance_m,left_m,right_m\n0,0,0\n1.5,0,0\n1.2,0,0\n", "road.csv").unwrap_err();
/// assert_eq!(e.to_string(), "road.csv line 4: distance_m must increase, got 1.2 after 1.5");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredProfile {
    /// Distances along the road, m, strictly increasing.
    pub distance_m: Vec<f64>,
    /// Left-track heights, m.
    pub left_m: Vec<f64>,
    /// Right-track heights, m.
    pub right_m: Vec<f64>,
}

impl MeasuredProfile {
    /// Parses CSV text; `source_name` (a file name) starts every error message,
    /// which gives the 1-based line number.
    pub fn parse_csv(text: &str, source_name: &str) -> Result<Self> {
        let err = |line: usize, message: String| Error::DataLine { source_name: source_name.to_string(), line, message };
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim().trim_start_matches('\u{feff}')));
        let (header_line, header) = lines
            .find(|(_, l)| !l.is_empty() && !l.starts_with('#'))
            .ok_or_else(|| err(1, format!("empty file, expected the header {ROAD_CSV_HEADER}")))?;
        let cols: Vec<&str> = header.split(',').map(str::trim).collect();
        if cols.join(",") != ROAD_CSV_HEADER {
            return Err(err(header_line, format!("header must be {ROAD_CSV_HEADER}, got {header}")));
        }
        let mut p = MeasuredProfile { distance_m: Vec::new(), left_m: Vec::new(), right_m: Vec::new() };
        let mut last_line = header_line;
        for (no, line) in lines.filter(|(_, l)| !l.is_empty() && !l.starts_with('#')) {
            last_line = no;
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != 3 {
                return Err(err(no, format!("expected 3 fields (distance_m,left_m,right_m), got {}", fields.len())));
            }
            let mut vals = [0.0; 3];
            for (k, name) in ["distance_m", "left_m", "right_m"].iter().enumerate() {
                let v: f64 = fields[k].parse().map_err(|_| err(no, format!("{name} is not a number: '{}'", fields[k])))?;
                if !v.is_finite() {
                    return Err(err(no, format!("{name} must be finite, got {}", fields[k])));
                }
                vals[k] = v;
            }
            if let Some(&prev) = p.distance_m.last() {
                if vals[0] <= prev {
                    return Err(err(no, format!("distance_m must increase, got {} after {}", vals[0], prev)));
                }
            }
            p.distance_m.push(vals[0]);
            p.left_m.push(vals[1]);
            p.right_m.push(vals[2]);
        }
        if p.distance_m.len() < 2 {
            return Err(err(last_line, format!("at least 2 data rows are needed, got {}", p.distance_m.len())));
        }
        Ok(p)
    }

    /// Reads and parses a road CSV file (a regular file of at most
    /// [`crate::io::MAX_ROAD_CSV_BYTES`]).
    pub fn read_csv(path: &Path) -> Result<Self> {
        let text = crate::io::read_input_text(path, crate::io::MAX_ROAD_CSV_BYTES)?;
        Self::parse_csv(&text, &path.display().to_string())
    }

    /// Both tracks on the profile's own grid, slopes piecewise constant
    /// (the exact derivative of the linear interpolation, taken from the
    /// interval ahead of each sample); zero before the first row, the last
    /// value held after the last. Heights are as in the file (the road
    /// shifts them to start at zero, see [`CsvRoadSpec`](super::CsvRoadSpec)).
    pub(crate) fn to_tracks(&self, fade_in_m: f64) -> TrackPair {
        let slopes = |z: &[f64]| -> Vec<f64> {
            let d = &self.distance_m;
            let mut s: Vec<f64> = (0..d.len() - 1).map(|i| (z[i + 1] - z[i]) / (d[i + 1] - d[i])).collect();
            s.push(0.0);
            s
        };
        TrackPair {
            grid: Grid::Points(self.distance_m.clone()),
            left: Track { z_m: self.left_m.clone(), slope: slopes(&self.left_m) },
            right: Track { z_m: self.right_m.clone(), slope: slopes(&self.right_m) },
            start_m: self.distance_m[0],
            fade_in_m,
        }
    }
}
