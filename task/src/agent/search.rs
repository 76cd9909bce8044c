//! The scratch space of the agent's breadth-first searches, and what a search for a caught
//! episode finds.

/// What [`super::Agent::caught_episode`] found.
pub(super) enum Caught {
    /// The episode goes on.
    Free,
    /// The episode is caught: it ends.
    Episode,
    /// The start is caught too: learning is over.
    Start,
}

/// Scratch space of the breadth-first search of [`super::Exploration::UntriedFirst`].
#[derive(Debug, Default)]
pub(super) struct Search {
    pub(super) stamp: Vec<u32>,
    pub(super) generation: u32,
    pub(super) parent: Vec<(u32, u8)>,
    pub(super) queue: Vec<u32>,
    pub(super) path: Vec<u32>,
}

impl Search {
    /// Starts a breadth-first search over `rows` rows from `row`: a fresh stamp generation
    /// (clearing the stamps when it wraps), `row` stamped and alone in the queue. Returns the
    /// generation.
    pub(super) fn begin(&mut self, rows: usize, row: usize) -> u32 {
        self.stamp.resize(rows, 0);
        self.parent.resize(rows, (0, 0));
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
        self.queue.clear();
        self.queue.push(row as u32);
        self.stamp[row] = self.generation;
        self.generation
    }
}
