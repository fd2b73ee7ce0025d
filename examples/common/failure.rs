//! What an example's `main` returns on an error (through `#[path]`, not library API):
//! any error, shown by its message. Returned from `main`, an `Err` is printed through
//! its `Debug`, which for the library's typed errors is their structure
//! (`InvalidParameter { field: "l0", .. }`); this one prints the message instead
//! ("invalid parameter `l0` = 0: finite and > 0"), which names the field and the value.

use std::error::Error;
use std::fmt;

/// An example's error, printed by its message.
pub struct Failure(Box<dyn Error>);

impl<E: Into<Box<dyn Error>>> From<E> for Failure {
    fn from(e: E) -> Self {
        Self(e.into())
    }
}

impl fmt::Debug for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}
