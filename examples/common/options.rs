//! Command-line values shared by the examples (through `#[path]`, not library API): the
//! solitary wave a paddle follows, particle shifting by either speed, and a parser for
//! values that must be positive.
#![allow(dead_code)]

use mps::dynamics::SolitaryTheory;
use mps::{Shifting, ShiftingSpeed};

/// Particle shifting with its default settings, scaled by each particle's speed relative
/// to its neighbours (`relative`, `ShiftingSpeed::Relative`) or by its own speed.
pub fn shifting(relative: bool) -> Shifting {
    Shifting {
        speed: if relative {
            ShiftingSpeed::Relative
        } else {
            ShiftingSpeed::Absolute
        },
        ..Shifting::default()
    }
}

/// How the summaries name the shifting settings: "off", "on", or "on (relative speed)".
pub fn shifting_label(on: bool, relative: bool) -> &'static str {
    match (on, relative) {
        (false, _) => "off",
        (true, false) => "on",
        (true, true) => "on (relative speed)",
    }
}

/// The solitary wave of the paddle's path (`--theory`).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Theory {
    /// Boussinesq's, k = √(3A/4h³): Goring's procedure (the case's).
    Boussinesq,
    /// Rayleigh's, k = √(3A/(4h²(h + A))): Guizien & Barthélemy's procedure.
    Rayleigh,
}

impl Theory {
    /// The name the summaries print.
    pub fn describe(self) -> &'static str {
        match self {
            Theory::Boussinesq => "Boussinesq's wave (Goring 1978)",
            Theory::Rayleigh => "Rayleigh's wave (Guizien & Barthelemy 2002)",
        }
    }
}

impl From<Theory> for SolitaryTheory {
    fn from(t: Theory) -> Self {
        match t {
            Theory::Boussinesq => SolitaryTheory::Boussinesq,
            Theory::Rayleigh => SolitaryTheory::Rayleigh,
        }
    }
}

/// Parses a number that must be finite and positive (an end time, a speed), for clap's
/// `value_parser`: NaN, infinity, zero and negative values are refused with the value.
pub fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} is not a finite number > 0")),
        Err(e) => Err(format!("{text:?} is not a number: {e}")),
    }
}
