//! Arrays of a fixed length read exactly: a TOML array with more numbers than the field holds is
//! an error, not silently cut (as the TOML reader does on its own), and a JSON one gets the same
//! message as a TOML one.

use serde::de::{Deserializer, Error};
use serde::Deserialize;

fn exactly<E: Error, const N: usize>(v: Vec<f64>) -> Result<[f64; N], E> {
    let n = v.len();
    v.try_into()
        .map_err(|_| E::invalid_length(n, &format!("exactly {N} numbers").as_str()))
}

/// Deserializes `[f64; N]` from a list of exactly `N` numbers.
pub(crate) fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    exactly(Vec::<f64>::deserialize(d)?)
}

/// Deserializes `Option<[f64; N]>` from a list of exactly `N` numbers.
pub(crate) fn option_array<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    Option::<Vec<f64>>::deserialize(d)?.map(exactly).transpose()
}
