//! The stair test's trials one by one: where each started, what it was commanded, how it ended
//! and how long it stood without progress, written by `eval stairs` as `trials.csv`
//! (docs/eval.md, "eval stairs").

use super::stairs::Direction;

/// One trial of the stair test, as `trials.csv` lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct StairsTrial {
    pub direction: Direction,
    pub height_m: f64,
    /// The trial's index within its height and direction.
    pub index: usize,
    /// The base's start, world x and y, m.
    pub start: [f64; 2],
    pub yaw: f64,
    /// The forward command, m/s.
    pub command_vx: f64,
    /// `success`, `fall` or `timeout`.
    pub end: &'static str,
    /// When the trial ended, s.
    pub time_s: f64,
    /// The farthest base x reached, as a fraction of the way from the start to the goal.
    pub progress: f64,
    /// The longest stretch without getting `stall_tolerance_m` farther, s.
    pub longest_stall_s: f64,
}

/// The header of `trials.csv`.
pub const TRIALS_CSV_HEADER: &str =
    "direction,height_m,index,start_x,start_y,yaw,command_vx,end,time_s,progress,longest_stall_s";

/// `trials` as CSV: the header, then one row per trial.
pub fn trials_csv(trials: &[StairsTrial]) -> String {
    let mut out = String::from(TRIALS_CSV_HEADER);
    out.push('\n');
    for t in trials {
        out.push_str(&format!(
            "{},{:.3},{},{:.4},{:.4},{:.4},{:.4},{},{:.2},{:.4},{:.2}\n",
            t.direction.name(),
            t.height_m,
            t.index,
            t.start[0],
            t.start[1],
            t.yaw,
            t.command_vx,
            t.end,
            t.time_s,
            t.progress,
            t.longest_stall_s
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_trial_is_one_row_under_the_header() {
        let t = StairsTrial {
            direction: Direction::Down,
            height_m: 0.15,
            index: 3,
            start: [10.8, 5.123456],
            yaw: -0.05,
            command_vx: 0.4,
            end: "timeout",
            time_s: 18.0,
            progress: 0.25,
            longest_stall_s: 12.34,
        };
        let csv = trials_csv(&[
            t.clone(),
            StairsTrial {
                index: 4,
                end: "success",
                ..t
            },
        ]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0], TRIALS_CSV_HEADER);
        assert_eq!(
            lines[1],
            "down,0.150,3,10.8000,5.1235,-0.0500,0.4000,timeout,18.00,0.2500,12.34"
        );
        assert!(lines[2].starts_with("down,0.150,4,") && lines[2].contains(",success,"));
        let columns = TRIALS_CSV_HEADER.split(',').count();
        assert!(lines.iter().all(|l| l.split(',').count() == columns));
    }
}
