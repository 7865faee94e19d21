//! Text and CSV rows shared by the simulation commands.

use experiment::Row;

/// The table header after a command-specific label column.
pub fn header(label: &str) -> String {
    format!(
        "{label}  saves goals wides stop  save rate [95% CI]    oracle body  oracle sensor  oracle drive  report"
    )
}

/// One table line.
pub fn line<L>(label: &str, r: &Row<L>, report: Option<f64>) -> String {
    let s = &r.summary;
    format!(
        "{label}  {:>5} {:>5} {:>5} {:>4}  {:>5.1}% [{:>4.1}, {:>4.1}]  {:>10.1}%  {:>12.1}%  {:>11.1}%  {}",
        s.saves,
        s.goals,
        s.wides,
        s.stopped,
        100.0 * s.save_rate,
        100.0 * s.wilson_95[0],
        100.0 * s.wilson_95[1],
        100.0 * s.oracle_body_rate,
        100.0 * s.oracle_sensor_rate,
        100.0 * s.oracle_drive_rate,
        report.map_or_else(|| "-".to_string(), |x| format!("{:.1}%", 100.0 * x)),
    )
}

/// CSV columns of a summary.
pub const CSV_HEADER: [&str; 11] = [
    "shots",
    "saves",
    "goals",
    "wides",
    "stopped",
    "save_rate",
    "wilson_low",
    "wilson_high",
    "oracle_body_rate",
    "oracle_sensor_rate",
    "oracle_drive_rate",
];

/// CSV fields of a summary, in [`CSV_HEADER`] order.
pub fn csv_fields<L>(r: &Row<L>) -> Vec<String> {
    let s = &r.summary;
    vec![
        s.shots.to_string(),
        s.saves.to_string(),
        s.goals.to_string(),
        s.wides.to_string(),
        s.stopped.to_string(),
        format!("{:.4}", s.save_rate),
        format!("{:.4}", s.wilson_95[0]),
        format!("{:.4}", s.wilson_95[1]),
        format!("{:.4}", s.oracle_body_rate),
        format!("{:.4}", s.oracle_sensor_rate),
        format!("{:.4}", s.oracle_drive_rate),
    ]
}
