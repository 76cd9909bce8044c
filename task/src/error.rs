//! The errors of the task layer.

use thiserror::Error;

/// Why a task could not be set up, learned or rolled out.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TaskError {
    /// The number of discs is zero.
    #[error("the number of discs must be at least 1, got 0")]
    NoDiscs,
    /// The number of discs is larger than the memory budget allows.
    #[error(
        "{discs} discs is too many: at most {max} are supported within 1 GiB of memory, because \
         learning needs about {bytes_per_state} bytes for each of the 3^n states (3^{max} states need about \
         {max_mib} MiB; 3^{discs} would need about {needed_mib} MiB)"
    )]
    TooManyDiscs {
        /// The number asked for.
        discs: usize,
        /// The largest number supported ([`crate::MAX_DISCS`]).
        max: usize,
        /// Memory per state \[bytes\].
        bytes_per_state: usize,
        /// Estimated memory for `max` discs \[MiB\].
        max_mib: u64,
        /// Estimated memory for `discs` discs \[MiB\].
        needed_mib: u64,
    },
    /// A bar number is outside 1..=3.
    #[error("the {which} bar must be 1, 2 or 3, got {bar}")]
    BarOutOfRange {
        /// Which bar: "start" or "goal".
        which: &'static str,
        /// The value given.
        bar: u8,
    },
    /// The start bar and the goal bar are the same.
    #[error("the start bar and the goal bar must differ, both are {bar}")]
    SameBars {
        /// The bar given for both.
        bar: u8,
    },
    /// The discount factor is outside the open interval (0, 1).
    #[error("the discount factor gamma must lie in (0, 1), got {gamma}")]
    GammaOutOfRange {
        /// The value given.
        gamma: f64,
    },
    /// The learning rate is outside the half-open interval (0, 1].
    #[error("the learning rate alpha must lie in (0, 1], got {alpha}")]
    AlphaOutOfRange {
        /// The value given.
        alpha: f64,
    },
    /// An exploration rate or its decay is outside [0, 1].
    #[error("the exploration parameter {name} must lie in [0, 1], got {value}")]
    EpsilonOutOfRange {
        /// Which parameter: "start", "end" or "decay".
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A budget of zero episodes or steps.
    #[error("the {what} budget must be at least 1, got 0")]
    EmptyBudget {
        /// "episode" or "step".
        what: &'static str,
    },
    /// Learning explored every state it could reach and none was the goal: every way to the
    /// goal needs a move that the environment forbids (e.g. motion in the loop found it
    /// impossible for the robot).
    #[error("no plan: the goal cannot be reached; learning tried every action in all {states} states reachable from the start (status {status:?}) and none of them is the goal, so every way to it needs a forbidden move")]
    GoalNotReached {
        /// States reached.
        states: usize,
        /// How learning stopped.
        status: crate::LearnStatus,
    },
    /// The roll-out of the post-optimised policy did not reach the goal.
    #[error("no plan: the post-optimised policy does not reach the goal; learning stopped with status {status:?} (try the coverage stop criterion or a larger budget)")]
    NoPlan {
        /// How learning stopped.
        status: crate::LearnStatus,
        /// What went wrong in the roll-out.
        source: RolloutError,
    },
}

/// Why a roll-out of a policy (Equation 5) stopped before the goal.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum RolloutError {
    /// The policy came back to a state it had already visited: it would run for ever.
    #[error("the policy cycles: after {step} moves it is back in row {row}, first visited at move {first_visit}")]
    Cycle {
        /// Moves made before the repetition.
        step: usize,
        /// The Q-matrix row of the repeated state.
        row: usize,
        /// The move after which that state was first reached.
        first_visit: usize,
    },
    /// The policy led to a state the agent never saw.
    #[error("the policy leaves what was learned: after {step} moves it reaches a state the agent never saw")]
    UnknownState {
        /// Moves made, the last one included.
        step: usize,
    },
    /// The start state is not in the agent's state store.
    #[error("the start state was never seen by the agent")]
    UnknownStart,
}
