//! The Q-matrix: one row per known state, one column per action.

use crate::ILLEGAL;

/// A Q-matrix: one row per known state, one column per action, flat in row-major order.
#[derive(Debug, Clone, PartialEq)]
pub struct QMatrix {
    actions: usize,
    values: Vec<f64>,
}

impl QMatrix {
    /// A 0 × `actions` matrix.
    pub fn new(actions: usize) -> Self {
        Self {
            actions,
            values: Vec::new(),
        }
    }

    /// A `rows` × `actions` matrix of zeros.
    pub fn zeros(rows: usize, actions: usize) -> Self {
        Self {
            actions,
            values: vec![0.0; rows * actions],
        }
    }

    /// The number of rows (known states).
    pub fn rows(&self) -> usize {
        self.values.len().checked_div(self.actions).unwrap_or(0)
    }

    /// The number of columns (actions).
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// Row `row`.
    pub fn row(&self, row: usize) -> &[f64] {
        &self.values[row * self.actions..(row + 1) * self.actions]
    }

    /// Q(row, action).
    pub fn get(&self, row: usize, action: usize) -> f64 {
        self.values[row * self.actions + action]
    }

    /// Sets Q(row, action).
    pub fn set(&mut self, row: usize, action: usize, value: f64) {
        self.values[row * self.actions + action] = value;
    }

    /// max over the actions of Q(row, ·).
    pub fn row_max(&self, row: usize) -> f64 {
        self.row(row).iter().copied().fold(ILLEGAL, f64::max)
    }

    /// Equation 5: the first action with the largest value in `row`.
    pub fn argmax(&self, row: usize) -> usize {
        let r = self.row(row);
        let mut best = 0;
        for (a, &v) in r.iter().enumerate() {
            if v > r[best] {
                best = a;
            }
        }
        best
    }

    /// Appends a row of zeros (a newly seen state).
    pub fn push_zero_row(&mut self) {
        self.values.extend(std::iter::repeat_n(0.0, self.actions));
    }

    /// The flat values, row-major.
    pub fn as_slice(&self) -> &[f64] {
        &self.values
    }

    pub(crate) fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.values
    }
}
