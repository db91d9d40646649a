//! `eval paper`'s summary (what `summary.json` holds), the paper's claims checked against it,
//! and `report.md` rendered from it (docs/eval.md, "eval paper"). The report is a function of
//! the summary alone, so its tables always say what the JSON says.

use serde::{Deserialize, Serialize};

use super::binomial::{Z95, wilson_interval};
use super::sine_tracking::{Oscillation, SineSegmentReport};
use super::stairs::StairsGait;

/// The labels the paper's claims are about.
pub const BR: &str = "BR";
pub const BR_GR: &str = "BR+GR";
pub const BR_ER: &str = "BR+ER";

/// The paper's hardware stair success (Go1, 5 trials per height) at 10, 15, 20 cm.
pub const PAPER_STAIRS: [(&str, [f64; 3]); 3] = [
    (BR, [0.6, 0.4, 0.4]),
    (BR_GR, [0.2, 0.0, 0.0]),
    (BR_ER, [1.0, 1.0, 1.0]),
];

/// The tripod bounds on the stairs: phase spread inside a group at most this, cycles.
pub const TRIPOD_SPREAD: f64 = 0.15;
/// ... and the groups this far from half a cycle apart at most, cycles.
pub const TRIPOD_OFFSET_TOLERANCE: f64 = 0.1;
/// BR+ER's stair success at every height, the reproduction's goal.
pub const STAIRS_GOAL: f64 = 0.95;

/// Successes out of trials, with the Wilson 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    pub successes: usize,
    pub trials: usize,
    pub success: f64,
    pub ci95: [f64; 2],
}

impl Rate {
    pub fn new(successes: usize, trials: usize) -> Rate {
        Rate {
            successes,
            trials,
            success: if trials == 0 {
                0.0
            } else {
                successes as f64 / trials as f64
            },
            ci95: wilson_interval(successes, trials, Z95),
        }
    }

    /// "86 % [78, 91]".
    pub fn cell(&self) -> String {
        format!(
            "{:.0} % [{:.0}, {:.0}]",
            100.0 * self.success,
            100.0 * self.ci95[0],
            100.0 * self.ci95[1]
        )
    }
}

/// The sine test's figures for one run (the trace stays out of the JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SineSummary {
    pub rms_error: [f64; 3],
    pub oscillation: Oscillation,
    pub falls: usize,
    pub measured_s: f64,
    pub duty_factor: Vec<f64>,
    pub group_phase_spread: Option<f64>,
    pub group_offset: Option<f64>,
    pub segments: Vec<SineSegmentReport>,
}

/// One run of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperRun {
    pub label: String,
    /// The run folder.
    pub run: String,
    /// Iterations in its metrics.csv (`null` without level columns).
    pub iterations: Option<f64>,
    /// `level/mean` at the last iteration.
    pub final_level: Option<f64>,
    /// Up, then down, by height.
    pub stairs_up: Vec<Rate>,
    pub stairs_down: Vec<Rate>,
    /// The gait on the highest stairs it climbed up.
    pub stairs_gait: Option<StairsGait>,
    pub sine: SineSummary,
    /// Files in the report folder.
    pub contact_png: Option<String>,
    pub velocity_png: String,
}

/// How a claim fared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Confirmed,
    NotConfirmed,
    /// A run the claim compares is missing.
    NotTested,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Confirmed => "confirmed",
            Verdict::NotConfirmed => "not confirmed",
            Verdict::NotTested => "not tested",
        }
    }
}

/// One of the paper's claims, as this reproduction measured it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub claim: String,
    /// What the paper reports.
    pub paper: String,
    /// The numbers here.
    pub evidence: String,
    pub verdict: Verdict,
}

/// Everything `eval paper` measured: `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperSummary {
    pub robot: String,
    pub heights_m: Vec<f64>,
    pub trials_per_cell: usize,
    /// The stairs of the sine test.
    pub sine_height_m: f64,
    pub sine_highpass_hz: f64,
    pub runs: Vec<PaperRun>,
    pub claims: Vec<Claim>,
    pub levels_png: Option<String>,
    pub signals_png: String,
    /// The command that made the report.
    pub command: String,
    pub wall_s: f64,
}

fn mean(v: &[Rate]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().map(|r| r.success).sum::<f64>() / v.len() as f64
    }
}

fn pct(v: &[Rate]) -> String {
    v.iter()
        .map(|r| format!("{:.0}", 100.0 * r.success))
        .collect::<Vec<_>>()
        .join("/")
}

/// The final mean level, or "n/a" for a run that logged none.
fn level_text(r: &PaperRun) -> String {
    r.final_level
        .map_or_else(|| "n/a".to_string(), |l| format!("{l:.2}"))
}

/// Whether a stair gait is a tripod by the bounds.
pub fn is_tripod(g: Option<&StairsGait>) -> bool {
    g.is_some_and(|g| {
        g.group_phase_spread.is_some_and(|s| s <= TRIPOD_SPREAD)
            && g.group_offset
                .is_some_and(|o| (o - 0.5).abs() <= TRIPOD_OFFSET_TOLERANCE)
    })
}

fn gait_text(g: Option<&StairsGait>) -> String {
    let opt = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.2}"));
    match g {
        Some(g) => format!(
            "spread {}, offset {} on {:.0} cm",
            opt(g.group_phase_spread),
            opt(g.group_offset),
            100.0 * g.height_m
        ),
        None => "no climb up".into(),
    }
}

/// The paper's claims, checked against `runs` (found by their labels BR, BR+GR, BR+ER).
pub fn check_claims(runs: &[PaperRun], heights_m: &[f64]) -> Vec<Claim> {
    let heights = heights_m
        .iter()
        .map(|h| format!("{:.0}", 100.0 * h))
        .collect::<Vec<_>>()
        .join("/");
    let find = |label: &str| runs.iter().find(|r| r.label == label);
    let (br, gr, er) = (find(BR), find(BR_GR), find(BR_ER));
    let mut claims = Vec::new();
    let untested = |claim: &str, paper: &str, needs: &[&str]| Claim {
        claim: claim.into(),
        paper: paper.into(),
        evidence: format!("needs runs labelled {}", needs.join(", ")),
        verdict: Verdict::NotTested,
    };
    let verdict = |ok: bool| {
        if ok {
            Verdict::Confirmed
        } else {
            Verdict::NotConfirmed
        }
    };

    let c = "The experience reward reaches harder terrain than basic rewards, with or without \
             gait rewards";
    let p = "terrain-difficulty curve: BR+ER highest";
    claims.push(match (br, gr, er) {
        (Some(b), Some(g), Some(e)) => {
            let level = |r: &PaperRun| r.final_level.unwrap_or(f64::NAN);
            Claim {
                claim: c.into(),
                paper: p.into(),
                evidence: format!(
                    "final mean level BR+ER {}, BR {}, BR+GR {}",
                    level_text(e),
                    level_text(b),
                    level_text(g)
                ),
                verdict: verdict(level(e) > level(b) && level(e) > level(g)),
            }
        }
        _ => untested(c, p, &[BR, BR_GR, BR_ER]),
    });

    let c = "Stair success orders BR+ER > BR > BR+GR";
    let p = "10/15/20 cm: BR+ER 100/100/100 %, BR 60/40/40 %, BR+GR 20/0/0 %";
    claims.push(match (br, gr, er) {
        (Some(b), Some(g), Some(e)) => {
            let (me, mb, mg) = (mean(&e.stairs_up), mean(&b.stairs_up), mean(&g.stairs_up));
            Claim {
                claim: c.into(),
                paper: p.into(),
                evidence: format!(
                    "up at {heights} cm: BR+ER {} %, BR {} %, BR+GR {} % (means {:.0}/{:.0}/{:.0} \
                     %)",
                    pct(&e.stairs_up),
                    pct(&b.stairs_up),
                    pct(&g.stairs_up),
                    100.0 * me,
                    100.0 * mb,
                    100.0 * mg
                ),
                verdict: verdict(me > mb && mb > mg),
            }
        }
        _ => untested(c, p, &[BR, BR_GR, BR_ER]),
    });

    let c = "BR+ER climbs every stair height (here: at least 95 % up)";
    let p = "BR+ER 100 % at 10, 15 and 20 cm";
    claims.push(match er {
        Some(e) => Claim {
            claim: c.into(),
            paper: p.into(),
            evidence: format!("BR+ER up at {heights} cm: {} %", pct(&e.stairs_up)),
            verdict: verdict(
                !e.stairs_up.is_empty() && e.stairs_up.iter().all(|r| r.success >= STAIRS_GOAL),
            ),
        },
        None => untested(c, p, &[BR_ER]),
    });

    let c = "Gait rewards kept on rough terrain hinder obstacle crossing (BR+GR below BR)";
    let p = "BR+GR 20/0/0 % against BR 60/40/40 %";
    claims.push(match (br, gr) {
        (Some(b), Some(g)) => Claim {
            claim: c.into(),
            paper: p.into(),
            evidence: format!(
                "up: BR+GR {} %, BR {} %; final level BR+GR {}, BR {}",
                pct(&g.stairs_up),
                pct(&b.stairs_up),
                level_text(g),
                level_text(b)
            ),
            verdict: verdict(mean(&g.stairs_up) < mean(&b.stairs_up)),
        },
        _ => untested(c, p, &[BR, BR_GR]),
    });

    let c = "With the experience reward the gait on stairs stays a tripod; with basic rewards \
             it is irregular";
    let p = "BR+ER: tripod groups in phase on 20 cm stairs; BR: bound-like, irregular";
    claims.push(match (br, er) {
        (Some(b), Some(e)) => {
            let (te, tb) = (
                is_tripod(e.stairs_gait.as_ref()),
                is_tripod(b.stairs_gait.as_ref()),
            );
            Claim {
                claim: c.into(),
                paper: p.into(),
                evidence: format!(
                    "BR+ER {} ({}), BR {} ({}); tripod = spread <= {TRIPOD_SPREAD}, offset \
                     0.5 +- {TRIPOD_OFFSET_TOLERANCE}",
                    gait_text(e.stairs_gait.as_ref()),
                    if te { "tripod" } else { "not a tripod" },
                    gait_text(b.stairs_gait.as_ref()),
                    if tb { "tripod" } else { "not a tripod" },
                ),
                verdict: verdict(te && !tb),
            }
        }
        _ => untested(c, p, &[BR, BR_ER]),
    });

    let c = "With the experience reward the robot tracks sine commands on stairs with less \
             error, and its base, torques and joint velocities oscillate less";
    let p = "BR+ER: minimal tracking error, stable torques and joint velocities; BR: more \
             oscillatory z velocity, torques, joint velocities";
    claims.push(match (br, er) {
        (Some(b), Some(e)) => {
            let lin = |r: &PaperRun| r.sine.rms_error[0].hypot(r.sine.rms_error[1]);
            let (oe, ob) = (e.sine.oscillation, b.sine.oscillation);
            let better = [
                lin(e) < lin(b),
                e.sine.rms_error[2] < b.sine.rms_error[2],
                oe.z_velocity < ob.z_velocity,
                oe.joint_torque < ob.joint_torque,
                oe.joint_velocity < ob.joint_velocity,
            ];
            Claim {
                claim: c.into(),
                paper: p.into(),
                evidence: format!(
                    "BR+ER vs BR: planar error {:.3} vs {:.3} m/s, yaw-rate error {:.3} vs \
                     {:.3} rad/s, z velocity {:.3} vs {:.3} m/s, torque {:.2} vs {:.2} N m, \
                     joint velocity {:.2} vs {:.2} rad/s (high-passed RMS); {} of 5 lower",
                    lin(e),
                    lin(b),
                    e.sine.rms_error[2],
                    b.sine.rms_error[2],
                    oe.z_velocity,
                    ob.z_velocity,
                    oe.joint_torque,
                    ob.joint_torque,
                    oe.joint_velocity,
                    ob.joint_velocity,
                    better.iter().filter(|&&x| x).count()
                ),
                verdict: verdict(better.iter().all(|&x| x)),
            }
        }
        _ => untested(c, p, &[BR, BR_ER]),
    });
    claims
}

/// `report.md` from the summary.
pub fn render_report(s: &PaperSummary) -> String {
    let mut md = String::new();
    let mut line = |t: &str| {
        md.push_str(t);
        md.push('\n');
    };
    let cm = |h: f64| format!("{:.0} cm", 100.0 * h);
    line("# The reward ablation: basic rewards, gait rewards, experience reward");
    line("");
    line(&format!(
        "Made by `{}` in {:.0} s from the runs below; every table here is read from \
         `summary.json` in this folder. Robot: {}. The paper's numbers are from its hardware \
         test (Go1, 5 trials per height); these are from simulation.",
        s.command, s.wall_s, s.robot
    ));
    line("");
    line("| run | folder | iterations | final mean terrain level |");
    line("|---|---|---|---|");
    for r in &s.runs {
        line(&format!(
            "| {} | `{}` | {} | {} |",
            r.label,
            r.run,
            r.iterations.map_or("-".into(), |i| format!("{i:.0}")),
            r.final_level.map_or("-".into(), |l| format!("{l:.2}"))
        ));
    }
    line("");
    line("## Claims");
    line("");
    line("| claim | the paper | here | verdict |");
    line("|---|---|---|---|");
    for c in &s.claims {
        line(&format!(
            "| {} | {} | {} | **{}** |",
            c.claim,
            c.paper,
            c.evidence,
            c.verdict.text()
        ));
    }
    line("");
    line("## Terrain difficulty");
    line("");
    match &s.levels_png {
        Some(png) => line(&format!(
            "Mean terrain level of each run against iteration (`level/mean` in its \
             metrics.csv).\n\n![terrain level]({png})"
        )),
        None => line("No run has level columns in its metrics.csv."),
    }
    line("");
    line("## Stairs");
    line("");
    line(&format!(
        "`eval stairs`: {} trials per height and direction; success with its Wilson 95 % \
         interval.",
        s.trials_per_cell
    ));
    for (title, up) in [("Up", true), ("Down", false)] {
        line("");
        line(&format!("**{title}**"));
        line("");
        let head: Vec<String> = s.heights_m.iter().map(|h| cm(*h)).collect();
        line(&format!("| run | {} |", head.join(" | ")));
        line(&format!("|---|{}", "---|".repeat(head.len())));
        for r in &s.runs {
            let rates = if up { &r.stairs_up } else { &r.stairs_down };
            let cells: Vec<String> = rates.iter().map(Rate::cell).collect();
            line(&format!("| {} | {} |", r.label, cells.join(" | ")));
        }
        if up && s.heights_m.len() == 3 {
            for (label, paper) in PAPER_STAIRS {
                let cells: Vec<String> = paper
                    .iter()
                    .map(|p| format!("{:.0} %", 100.0 * p))
                    .collect();
                line(&format!("| paper, {label} | {} |", cells.join(" | ")));
            }
        }
    }
    line("");
    line(&format!(
        "## Sine tracking on the {} stairs",
        cm(s.sine_height_m)
    ));
    line("");
    line(&format!(
        "Velocity commands as sines (each segment from the foot of the flight; docs/eval.md). \
         Tracking: RMS of commanded minus measured velocity. Oscillation: RMS of the signal \
         after a first-order high-pass at {} Hz.",
        s.sine_highpass_hz
    ));
    line("");
    line(
        "| run | vx error (m/s) | vy error (m/s) | yaw-rate error (rad/s) | z velocity (m/s) | \
         joint torque (N m) | joint velocity (rad/s) | falls | spread | offset |",
    );
    line("|---|---|---|---|---|---|---|---|---|---|");
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.2}"));
    for r in &s.runs {
        let e = r.sine.rms_error;
        let o = r.sine.oscillation;
        line(&format!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {} | {} | {} |",
            r.label,
            e[0],
            e[1],
            e[2],
            o.z_velocity,
            o.joint_torque,
            o.joint_velocity,
            r.sine.falls,
            opt(r.sine.group_phase_spread),
            opt(r.sine.group_offset)
        ));
    }
    line("");
    line(&format!(
        "![z velocity, joint torque and joint velocity]({})",
        s.signals_png
    ));
    for r in &s.runs {
        line("");
        line(&format!(
            "![{} velocity tracking]({})",
            r.label, r.velocity_png
        ));
    }
    line("");
    line("## Contact diagrams on the stairs");
    for r in &s.runs {
        line("");
        line(&format!(
            "**{}**: {}",
            r.label,
            gait_text(r.stairs_gait.as_ref())
        ));
        if let Some(g) = &r.stairs_gait {
            let duty: Vec<String> = g.duty_factor.iter().map(|d| format!("{d:.2}")).collect();
            line(&format!(
                "over {} climbs; duty factor per foot {}.",
                g.climbs,
                duty.join(", ")
            ));
        }
        if let Some(png) = &r.contact_png {
            line("");
            line(&format!("![{} on the stairs]({png})", r.label));
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: [f64; 3] = [0.1, 0.15, 0.2];

    fn run(label: &str, level: f64, up: [usize; 3], osc: f64) -> PaperRun {
        PaperRun {
            label: label.into(),
            run: format!("runs/{label}"),
            iterations: Some(10.0),
            final_level: Some(level),
            stairs_up: up.iter().map(|&k| Rate::new(k, 100)).collect(),
            stairs_down: vec![Rate::new(50, 100); 3],
            stairs_gait: None,
            sine: SineSummary {
                rms_error: [osc, osc, osc],
                oscillation: Oscillation {
                    z_velocity: osc,
                    joint_torque: osc,
                    joint_velocity: osc,
                },
                falls: 0,
                measured_s: 1.0,
                duty_factor: vec![],
                group_phase_spread: None,
                group_offset: None,
                segments: vec![],
            },
            contact_png: None,
            velocity_png: format!("{label}.png"),
        }
    }

    #[test]
    fn the_papers_ordering_confirms_and_its_reverse_does_not() {
        let runs = [
            run(BR, 3.0, [60, 40, 40], 0.2),
            run(BR_GR, 1.0, [20, 0, 0], 0.3),
            run(BR_ER, 6.0, [100, 96, 95], 0.1),
        ];
        let claims = check_claims(&runs, &H);
        assert_eq!(claims.len(), 6);
        // The gait claim needs measured gaits; every other one holds.
        for (k, c) in claims.iter().enumerate() {
            let want = if k == 4 {
                Verdict::NotConfirmed
            } else {
                Verdict::Confirmed
            };
            assert_eq!(c.verdict, want, "{}: {}", c.claim, c.evidence);
        }
        let reversed = [
            run(BR, 3.0, [60, 40, 40], 0.2),
            run(BR_GR, 6.0, [90, 80, 70], 0.3),
            run(BR_ER, 1.0, [20, 0, 0], 0.4),
        ];
        for c in check_claims(&reversed, &H) {
            assert_eq!(c.verdict, Verdict::NotConfirmed, "{}", c.claim);
        }
        // Without BR+GR the comparisons that need it are not tested.
        let two = check_claims(&runs[..1], &H);
        assert!(two.iter().all(|c| c.verdict == Verdict::NotTested));
    }

    #[test]
    fn the_report_tables_are_the_summarys_numbers() {
        let runs = vec![
            run(BR, 3.0, [60, 40, 40], 0.2),
            run(BR_ER, 6.0, [86, 0, 0], 0.1),
        ];
        let s = PaperSummary {
            robot: "hexapod".into(),
            heights_m: vec![0.1, 0.15, 0.2],
            trials_per_cell: 100,
            sine_height_m: 0.1,
            sine_highpass_hz: 1.0,
            claims: check_claims(&runs, &H),
            runs,
            levels_png: Some("levels.png".into()),
            signals_png: "signals.png".into(),
            command: "gaitforge eval paper".into(),
            wall_s: 1.0,
        };
        let md = render_report(&s);
        assert!(
            md.contains("| BR+ER | 86 % [78, 91] | 0 % [0, 4] | 0 % [0, 4] |"),
            "{md}"
        );
        assert!(md.contains("| paper, BR+GR | 20 % | 0 % | 0 % |"));
        assert!(md.contains("![terrain level](levels.png)"));
        assert!(md.contains("**not tested**"));
    }
}
