//! A fixed-capacity ring buffer of equally long vectors: the past samples a
//! formula or a backward difference needs.

use crate::error::check_len;
use crate::{CoreError, Result};

/// The most recent `capacity` vectors of length `dim`, newest first, in
/// caller-chosen storage (`Vec<f64>` with `alloc`, or any `&mut [f64]`).
///
/// Pushing never allocates.
#[derive(Clone, Debug)]
pub struct History<S> {
    storage: S,
    dim: usize,
    capacity: usize,
    head: usize,
    len: usize,
}

impl<S: AsRef<[f64]> + AsMut<[f64]>> History<S> {
    /// Storage length needed for `capacity` vectors of length `dim`.
    pub const fn storage_len(dim: usize, capacity: usize) -> usize {
        dim * capacity
    }

    /// Wraps `storage` (at least `dim · capacity` long).
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] when the storage is too short.
    pub fn with_storage(storage: S, dim: usize, capacity: usize) -> Result<Self> {
        let need = Self::storage_len(dim, capacity);
        if storage.as_ref().len() < need {
            return Err(CoreError::Input(crate::InputError::DimensionMismatch {
                what: "history storage",
                expected: need,
                found: storage.as_ref().len(),
            }));
        }
        Ok(Self {
            storage,
            dim,
            capacity,
            head: 0,
            len: 0,
        })
    }

    /// Length of each stored vector.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// How many vectors it keeps at most.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// How many vectors it holds now.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Forgets every stored vector.
    pub fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }

    /// Stores `x` as the newest vector, dropping the oldest when full.
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] or [`crate::InputError::NotFinite`]; then
    /// nothing is stored.
    #[inline]
    pub fn push(&mut self, x: &[f64]) -> Result<()> {
        crate::check_input("history sample", x, self.dim)?;
        if self.capacity == 0 {
            return Ok(());
        }
        self.head = if self.head + 1 == self.capacity {
            0
        } else {
            self.head + 1
        };
        let at = self.head * self.dim;
        self.storage.as_mut()[at..at + self.dim].copy_from_slice(x);
        self.len = (self.len + 1).min(self.capacity);
        Ok(())
    }

    /// Ring slot of the `age`-th most recent vector (`age < capacity`),
    /// without a division.
    #[inline]
    fn slot(&self, age: usize) -> usize {
        if age <= self.head {
            self.head - age
        } else {
            self.head + self.capacity - age
        }
    }

    /// The `age`-th most recent vector (0 = newest), if held.
    pub fn get(&self, age: usize) -> Option<&[f64]> {
        if age >= self.len {
            return None;
        }
        let at = self.slot(age) * self.dim;
        Some(&self.storage.as_ref()[at..at + self.dim])
    }

    /// `out = Σ_j weights[j] · (j-th most recent vector)`, over the first
    /// `weights.len()` ages (all of which must be held).
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] when `out` has the wrong length or
    /// fewer vectors are held than weights given.
    pub fn combine(&self, weights: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("combination output", out, self.dim)?;
        if weights.len() > self.len {
            return Err(CoreError::Input(crate::InputError::DimensionMismatch {
                what: "history depth",
                expected: weights.len(),
                found: self.len,
            }));
        }
        out.iter_mut().for_each(|o| *o = 0.0);
        for (age, &w) in weights.iter().enumerate() {
            let at = self.slot(age) * self.dim;
            let x = &self.storage.as_ref()[at..at + self.dim];
            for (o, &xi) in out.iter_mut().zip(x) {
                *o += w * xi;
            }
        }
        Ok(())
    }
}

#[cfg(feature = "alloc")]
impl History<alloc::vec::Vec<f64>> {
    /// A history owning a `Vec` of the right size (allocated once, here).
    pub fn new(dim: usize, capacity: usize) -> Self {
        Self {
            storage: alloc::vec![0.0; dim * capacity],
            dim,
            capacity,
            head: 0,
            len: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_buffer_keeps_newest_first() {
        let mut buf = [0.0; 6];
        let mut h = History::with_storage(&mut buf[..], 2, 3).unwrap();
        assert!(h.get(0).is_none());
        for k in 0..5 {
            h.push(&[k as f64, -(k as f64)]).unwrap();
        }
        assert_eq!(h.len(), 3);
        assert_eq!(h.get(0).unwrap(), &[4.0, -4.0]);
        assert_eq!(h.get(2).unwrap(), &[2.0, -2.0]);
        assert!(h.get(3).is_none());
        let mut out = [0.0; 2];
        h.combine(&[1.0, -1.0], &mut out).unwrap();
        assert_eq!(out, [1.0, -1.0]);
        assert!(h.combine(&[1.0; 4], &mut out).is_err());
        // A bad sample is refused and leaves the history unchanged.
        assert!(h.push(&[f64::NAN, 0.0]).is_err());
        assert!(h.push(&[1.0]).is_err());
        assert_eq!(h.get(0).unwrap(), &[4.0, -4.0]);
    }

    #[test]
    fn short_storage_is_an_error() {
        let mut buf = [0.0; 5];
        assert!(History::with_storage(&mut buf[..], 2, 3).is_err());
    }
}
