//! The modes the commands take, as clap value enums, each standing for the library's enum.

use clap::ValueEnum;
use planner::feasibility::{Feasibility, TaskCosts};
use planner::pipeline::TimingMode;

/// `--timing`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TimingArg {
    /// The timing layer, stopping only for the gripper and at detour waypoints.
    Blended,
    /// Stop at every waypoint, S-curves.
    Stops,
    /// Each direct gripper-to-gripper piece blended with its lines raised above their tops
    /// (the transfer starts as soon as the carried disc clears the bars); blended where that
    /// does not validate.
    Optimised,
}

impl From<TimingArg> for TimingMode {
    fn from(t: TimingArg) -> Self {
        match t {
            TimingArg::Blended => TimingMode::Blended,
            TimingArg::Stops => TimingMode::Stops,
            TimingArg::Optimised => TimingMode::Optimised,
        }
    }
}

/// `--feasibility`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FeasibilityArg {
    /// The game's rules only.
    Rules,
    /// Also the motion layer: reach and collision-free transfers in this cell.
    Motion,
}

impl From<FeasibilityArg> for Feasibility {
    fn from(f: FeasibilityArg) -> Self {
        match f {
            FeasibilityArg::Rules => Feasibility::Rules,
            FeasibilityArg::Motion => Feasibility::Motion,
        }
    }
}

/// `--task-costs`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TaskCostsArg {
    /// Fewest moves.
    Moves,
    /// The motion time of the moves, i.e. the cycle time.
    Time,
}

impl From<TaskCostsArg> for TaskCosts {
    fn from(c: TaskCostsArg) -> Self {
        match c {
            TaskCostsArg::Moves => TaskCosts::Moves,
            TaskCostsArg::Time => TaskCosts::Time,
        }
    }
}

/// The name a value enum takes on the command line.
pub fn name(value: &impl ValueEnum) -> String {
    value
        .to_possible_value()
        .map(|v| v.get_name().to_owned())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_mode_names_the_library_enum_it_stands_for() {
        assert_eq!(TimingMode::from(TimingArg::Stops), TimingMode::Stops);
        assert_eq!(
            Feasibility::from(FeasibilityArg::Motion),
            Feasibility::Motion
        );
        assert_eq!(TaskCosts::from(TaskCostsArg::Time), TaskCosts::Time);
        assert_eq!(name(&TaskCostsArg::Time), "time");
        assert_eq!(name(&TimingArg::Blended), "blended");
        assert_eq!(
            TimingMode::from(TimingArg::Optimised),
            TimingMode::Optimised
        );
        assert_eq!(name(&TimingArg::Optimised), "optimised");
    }

    #[test]
    fn tamp_plan_times_as_the_library_does_by_default() {
        use clap::Parser;
        let cli = crate::cli::Cli::try_parse_from(["tamp", "plan"]).unwrap();
        let crate::cli::Command::Plan(args) = cli.command else {
            panic!("not the plan subcommand: {:?}", cli.command);
        };
        assert_eq!(TimingMode::from(args.timing), TimingMode::default());
        assert_eq!(
            planner::pipeline::PlanOptions::default().timing,
            TimingMode::Optimised
        );
    }
}
