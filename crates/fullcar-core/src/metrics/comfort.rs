//! The comfort scale of ISO 2631-1:1997 Annex C (public transport).

use crate::error::{Error, Result};

/// A comfort class of ISO 2631-1 Annex C.3 for an overall weighted
/// acceleration value `a_w` (m/s^2). The standard's ranges overlap:
///
/// | class | `a_w`, m/s^2 |
/// | --- | --- |
/// | not uncomfortable | < 0.315 |
/// | a little uncomfortable | 0.315 to 0.63 |
/// | fairly uncomfortable | 0.5 to 1 |
/// | uncomfortable | 0.8 to 1.6 |
/// | very uncomfortable | 1.25 to 2.5 |
/// | extremely uncomfortable | > 2 |
///
/// ```
/// use fullcar_core::metrics::ComfortClass;
/// assert_eq!(ComfortClass::FairlyUncomfortable.label(), "fairly uncomfortable");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ComfortClass {
    /// `a_w < 0.315`.
    NotUncomfortable,
    /// `0.315 <= a_w < 0.63`.
    ALittleUncomfortable,
    /// `0.5 <= a_w < 1`.
    FairlyUncomfortable,
    /// `0.8 <= a_w < 1.6`.
    Uncomfortable,
    /// `1.25 <= a_w < 2.5`.
    VeryUncomfortable,
    /// `a_w > 2`.
    ExtremelyUncomfortable,
}

impl ComfortClass {
    /// Every class with its range `[lo, hi)` in m/s^2 (the last is `(2, inf)`).
    pub const RANGES: [(ComfortClass, f64, f64); 6] = [
        (ComfortClass::NotUncomfortable, 0.0, 0.315),
        (ComfortClass::ALittleUncomfortable, 0.315, 0.63),
        (ComfortClass::FairlyUncomfortable, 0.5, 1.0),
        (ComfortClass::Uncomfortable, 0.8, 1.6),
        (ComfortClass::VeryUncomfortable, 1.25, 2.5),
        (ComfortClass::ExtremelyUncomfortable, 2.0, f64::INFINITY),
    ];

    /// The standard's wording, lower case.
    pub fn label(self) -> &'static str {
        match self {
            ComfortClass::NotUncomfortable => "not uncomfortable",
            ComfortClass::ALittleUncomfortable => "a little uncomfortable",
            ComfortClass::FairlyUncomfortable => "fairly uncomfortable",
            ComfortClass::Uncomfortable => "uncomfortable",
            ComfortClass::VeryUncomfortable => "very uncomfortable",
            ComfortClass::ExtremelyUncomfortable => "extremely uncomfortable",
        }
    }

    fn contains(self, lo: f64, hi: f64, a: f64) -> bool {
        match self {
            ComfortClass::ExtremelyUncomfortable => a > lo,
            _ => lo <= a && a < hi,
        }
    }
}

/// Every class whose range holds `a_w_mps2` (one or two, mildest first).
/// An error if the value is negative or not finite.
///
/// ```
/// use fullcar_core::metrics::{comfort_class, ComfortClass};
/// assert_eq!(comfort_class(0.2).unwrap(), vec![ComfortClass::NotUncomfortable]);
/// assert_eq!(comfort_class(0.9).unwrap(), vec![ComfortClass::FairlyUncomfortable, ComfortClass::Uncomfortable]);
/// ```
pub fn comfort_class(a_w_mps2: f64) -> Result<Vec<ComfortClass>> {
    if !a_w_mps2.is_finite() || a_w_mps2 < 0.0 {
        return Err(Error::invalid("a_w_mps2", "must be finite and >= 0", a_w_mps2));
    }
    Ok(ComfortClass::RANGES.iter().filter(|(c, lo, hi)| c.contains(*lo, *hi, a_w_mps2)).map(|(c, _, _)| *c).collect())
}

/// The labels of [`comfort_class`] joined by `" / "`, e.g.
/// `"fairly uncomfortable / uncomfortable"`.
///
/// ```
/// use fullcar_core::metrics::comfort_label;
/// assert_eq!(comfort_label(0.55).unwrap(), "a little uncomfortable / fairly uncomfortable");
/// ```
pub fn comfort_label(a_w_mps2: f64) -> Result<String> {
    Ok(comfort_class(a_w_mps2)?.iter().map(|c| c.label()).collect::<Vec<_>>().join(" / "))
}
