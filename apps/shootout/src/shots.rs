//! `shootout shots`: one configuration over a shot set, shot by shot.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use experiment::{
    Experiment, Row, SeriesConfig, SeriesTrace, ShotRecord, Summary, SweepPoint, TracedCycle,
};
use sim::Outcome;

use crate::setup::{ModelArgs, SeriesArgs, ShotSetChoice, progress, shot_set};
use crate::{against_single, args, gap_bounds, kick_point, plot, table};

/// Arguments of `shootout shots`.
#[derive(Args, Debug)]
pub struct ShotsArgs {
    /// Which shots.
    #[arg(long, value_enum, default_value = "seed-2003")]
    pub set: ShotSetChoice,
    /// Number of random shots (with --set random or kicker-balls).
    #[arg(long, default_value_t = 1000)]
    pub count: usize,
    /// Speed range LOW,HIGH of random shots, m/s (2,4 like the report; 2,10 for today's kicks).
    #[arg(long, value_parser = args::pair)]
    pub speed_range: Option<[f64; 2]>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// One cell of the report's sweep, DEPTH,WIDTH,RADIUS (m): the keeper with
    /// that danger zone and arc radius, as `sweep` runs it.
    #[arg(long, value_parser = args::triple)]
    pub cell: Option<[f64; 3]>,
    /// Print the goals conceded broken down by start depth, aim and speed, and
    /// whether each bound calls them savable.
    #[arg(long)]
    pub losses: bool,
    /// Per-shot CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Play only shot number N of the set and print its control cycles, one
    /// line each, goal frame: the time after the kick (t_s), the keeper's
    /// true pose (kx, ky, kphi) and the ball's true centre (bx, by) when the
    /// cycle's command was applied, the behaviour and task, the track's
    /// status, estimate (ex, ey) and velocity (evx, evy), the command (u, w),
    /// the task's target (tx, ty), and KICK when the kicker fires.
    /// With --series: the series that holds shot N, every cycle of it, each
    /// line led by the set index of the shot in play (during a gap, the one
    /// kicked next), t_s counted from the series' first kick.
    #[arg(long, value_name = "N")]
    pub trace: Option<usize>,
    #[command(flatten)]
    pub series: SeriesArgs,
    /// With --series: where the keeper stood at each kick but a series'
    /// first, against the arc pose a single shot starts it on (the arc point
    /// for that ball, heading along the arc): its distance from that point
    /// and its axis's turn from the arc's heading, by the task it ran in its
    /// last cycle before the kick, with the goals among those kicks and the
    /// kicks the drive bound concedes too (from where the keeper stands).
    /// Needs --series-len 2 or more; a kick with no cycle where its ball
    /// lies at the kick point is counted apart.
    #[arg(long, requires = "series", conflicts_with_all = ["trace", "csv", "plot", "losses"])]
    pub at_kick: bool,
    /// With --series: each kick but a series' first against the same shot
    /// played alone (the keeper on its arc, `--pre-kick-s` as given): the
    /// shots lost only in series and only alone, those lost only in series
    /// by where the keeper stood at the kick (off its arc point by more than
    /// 0.1 m, turned by more than 0.3 rad, the drive bound's verdict from
    /// there), the kicks whose ball the tracker confirmed moving (faster
    /// than 1 m/s) on a later cycle after the kick than alone, and of the
    /// kicks saved alone that the drive bound saves from the pose at the
    /// kick, the goals with the keeper turned by at most 0.3 rad and more.
    #[arg(long, requires = "series", conflicts_with_all = ["trace", "csv", "plot", "losses", "at_kick"])]
    pub against_single: bool,
    /// With --series (the teleported ball): what the drive bound saves of
    /// each kick but a series' first for a keeper at rest at other poses
    /// told the next shot whole when its ball appears, --gap-s before the
    /// kick: where ours stood then, on its arc for the ball in play then, at
    /// the arc's middle, on its arc for the next ball; beside the series'
    /// own drive bound (where ours stood at the kick). An upper bound for any
    /// keeper that stood there when the ball appeared.
    #[arg(long, requires = "series", conflicts_with_all = ["trace", "csv", "plot", "losses", "at_kick", "against_single"])]
    pub gap_bounds: bool,
    /// With --gap-bounds: one more row for a keeper standing at this pose
    /// when each ball appears, X,Y,HEADING (goal frame, m, rad); repeatable.
    #[arg(long, requires = "gap_bounds", value_parser = args::triple, value_name = "X,Y,HEADING")]
    pub stand_at: Vec<[f64; 3]>,
    /// With --series (the teleported ball): the most a keeper can save that
    /// knows, when each ball appears, where it lies but not where it will be
    /// kicked — at rest at a pose of a grid in front of the goal then, moving
    /// in the gap as its drive allows, and meeting the shot as the drive bound
    /// does — for the best pose of the grid (experiment::gap_knowledge).
    #[arg(long, requires = "series", conflicts_with_all = ["trace", "csv", "plot", "losses", "at_kick", "against_single", "gap_bounds"])]
    pub kick_point_bound: bool,
    /// With --kick-point-bound: the count at the centres of the finest grid
    /// only (a tighter estimate, not a bound between the centres).
    #[arg(long, requires = "kick_point_bound")]
    pub centres: bool,
    /// With --kick-point-bound: the finest grid's cell side, m (where the
    /// keeper saves most: 0.4 m either side of the goal's axis, 0.2–0.6 m out).
    #[arg(long, requires = "kick_point_bound", value_parser = args::positive, default_value_t = 0.025)]
    pub finest_step_m: f64,
    /// With --kick-point-bound: a map (.svg or .png) of the bound over the
    /// area in front of the goal (the second grid; with --centres the finest),
    /// each position at its best heading.
    #[arg(long, requires = "kick_point_bound")]
    pub kick_point_plot: Option<PathBuf>,
    /// With --kick-point-bound: the finest grid's headings per turn.
    #[arg(long, requires = "kick_point_bound", default_value_t = 64)]
    pub finest_headings: usize,
    /// Picture of the field with every shot coloured by outcome (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: &ShotsArgs) -> Result<()> {
    let mut config = a.model.experiment()?;
    if let Some([depth_m, width_m, radius_m]) = a.cell {
        config.keeper = SweepPoint {
            test: 0,
            depth_m,
            width_m,
            radius_m,
            report_rate: None,
        }
        .apply(config.keeper);
    }
    let exp = Experiment::new(config)?;
    let start = experiment::arc_start(&exp.config().keeper);
    let shots = shot_set(a.set, a.count, a.model.seed, a.speed_range, Some(&start))?;
    let series = a.series.config()?;
    if let Some(n) = a.trace {
        let shot = shots
            .get(n)
            .with_context(|| format!("--trace {n}: the set has {} shots", shots.len()))?;
        return match &series {
            Some(series) => print_series_trace(&exp, &shots, series, n),
            None => print_trace(&exp, shot, n),
        };
    }
    if let (true, Some(series)) = (a.at_kick, &series) {
        return print_at_kick(&exp, &shots, series, &start);
    }
    if let (true, Some(series)) = (a.against_single, &series) {
        return against_single::print(&exp, &shots, series, &start);
    }
    if let (true, Some(series)) = (a.kick_point_bound, &series) {
        let finest = (a.finest_step_m, a.finest_headings);
        let plot = a.kick_point_plot.as_deref();
        return kick_point::print(&exp, &shots, series, finest, a.centres, plot);
    }
    if let (true, Some(series)) = (a.gap_bounds, &series) {
        return gap_bounds::print(&exp, &shots, series, &start, &a.stand_at);
    }
    let bar = progress(shots.len(), "shots");
    let started = std::time::Instant::now();
    let records = match &series {
        Some(series) => exp.run_series(&shots, series, &|| bar.inc(1))?,
        None => exp.run_all(&shots, &|| bar.inc(1))?,
    };
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let row = Row {
        label: (),
        summary: Summary::of(&records),
        knowledge_s: exp.knowledge_s(),
    };
    println!(
        "{} shots, model {:?}, {:.2} s ({:.0} shots/s)",
        shots.len(),
        exp.config().model,
        elapsed,
        shots.len() as f64 / elapsed
    );
    println!("{}", table::header("set"));
    println!("{}", table::line("   ", &row, None));
    println!(
        "sensing: the keeper can know a shot {:.2} s after the kick at the earliest",
        exp.knowledge_s()
    );
    if a.losses {
        print_losses(&records);
    }
    if let Some(path) = &a.csv {
        write_csv(path, &records).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &a.plot {
        plot::shots(path, &records, &exp.config().keeper.field)
            .with_context(|| format!("cannot plot {}", path.display()))?;
        println!("plot: {}", path.display());
    }
    Ok(())
}

/// The goals conceded, counted by start depth, aim and speed, and by the bounds'
/// verdicts (savable by the sensor bound; by the drive bound too).
fn print_losses(records: &[ShotRecord]) {
    let goals: Vec<&ShotRecord> = records
        .iter()
        .filter(|r| r.result.outcome == Outcome::Goal)
        .collect();
    let savable =
        |f: fn(&ShotRecord) -> Option<bool>| goals.iter().filter(|r| f(r) == Some(true)).count();
    println!(
        "goals conceded: {} ({} the sensor bound saves, {} the drive bound saves)",
        goals.len(),
        savable(|r| r.oracle_sensor),
        savable(|r| r.oracle_drive)
    );
    type Key = fn(&ShotRecord) -> f64;
    let keys: [(&str, Key); 3] = [
        ("start y [m]", |r| r.shot.start.y),
        ("aim x [m]", |r| r.shot.aim_x_m),
        ("speed [m/s]", |r| r.shot.speed_mps),
    ];
    for (name, key) in keys {
        let mut bins: Vec<(f64, usize, usize)> = Vec::new();
        for r in &goals {
            // Bins of 0.1 (the grid's values fall on them).
            let v = (key(r) * 10.0).round() / 10.0;
            let drive = usize::from(r.oracle_drive == Some(true));
            match bins.iter_mut().find(|(b, ..)| (*b - v).abs() < 1e-9) {
                Some(bin) => {
                    bin.1 += 1;
                    bin.2 += drive;
                }
                None => bins.push((v, 1, drive)),
            }
        }
        bins.sort_by(|a, b| a.0.total_cmp(&b.0));
        let cells: Vec<String> = bins
            .iter()
            .map(|(v, n, d)| format!("{v}: {n} ({d})"))
            .collect();
        println!("  by {name}: {}", cells.join(", "));
    }
}

/// One shot's control cycles, one line each (`--trace`).
fn print_trace(exp: &Experiment, shot: &sim::Shot, n: usize) -> Result<()> {
    let (record, cycles) = exp.trace_shot(shot, n as u64)?;
    let to_goal = exp.config().keeper.field.world_to_goal();
    println!("{}", shot_line(n, &record));
    println!("{}", cycle_header());
    for c in &cycles {
        println!("{}", cycle_line(&to_goal, c));
    }
    Ok(())
}

/// The control cycles of the series that holds shot `n` (`--trace` with
/// `--series`): its shots, then its cycles, each led by the shot in play.
fn print_series_trace(
    exp: &Experiment,
    shots: &[sim::Shot],
    series: &SeriesConfig,
    n: usize,
) -> Result<()> {
    let trace = exp.trace_series(shots, series, n)?;
    let to_goal = exp.config().keeper.field.world_to_goal();
    let first = n - n % series.shots_per_series;
    for (k, record) in trace.records.iter().enumerate() {
        println!("{}", shot_line(first + k, record));
    }
    println!("{:>5} {}", "shot", cycle_header());
    for (shot, c) in &trace.cycles {
        println!("{shot:5} {}", cycle_line(&to_goal, c));
    }
    Ok(())
}

/// A kick of a series, as `--at-kick` counts it.
struct AtKick {
    task: messages::Task,
    off_m: f64,
    turn_rad: f64,
    goal: bool,
    drive_goal: bool,
}

/// `--at-kick`: every series traced ([`Experiment::trace_series`]); at each
/// kick but a series' first, the keeper's true pose in its last cycle with
/// the ball still lying at the kick point, against `start.for_shot`.
fn print_at_kick(
    exp: &Experiment,
    shots: &[sim::Shot],
    series: &SeriesConfig,
    start: &sim::ArcStart,
) -> Result<()> {
    let mut kicks = Vec::new();
    let not_found = each_kick(exp, shots, series, start, "--at-kick", |_, record, at| {
        kicks.push(AtKick {
            task: at.cycle.output.trace.task,
            off_m: at.off_m,
            turn_rad: at.turn_rad,
            goal: record.result.outcome == Outcome::Goal,
            drive_goal: record.oracle_drive == Some(false),
        });
        Ok(())
    })?;
    println!(
        "at the kick (every kick but a series' first): the keeper's distance from its arc point for that ball, and its axis's turn from the arc's heading (either way)"
    );
    println!(
        "{} kicks ({not_found} not found: no cycle with the ball at rest at its kick point)",
        kicks.len() + not_found
    );
    println!(
        "{:<12} {:>5} {:>5} {:>11} {:>10} {:>9} {:>11} {:>12}",
        "task",
        "kicks",
        "goals",
        "drive goals",
        "off median",
        "off > 0.1",
        "turn median",
        "turn > 0.3"
    );
    let mut tasks: Vec<messages::Task> = kicks.iter().map(|k| k.task).collect();
    tasks.sort_by_key(|t| t.name());
    tasks.dedup();
    println!("{}", at_kick_line("all", &kicks.iter().collect::<Vec<_>>()));
    for t in tasks {
        let of: Vec<&AtKick> = kicks.iter().filter(|k| k.task == t).collect();
        println!("{}", at_kick_line(t.name(), &of));
    }
    Ok(())
}

/// Where the keeper stood at a series' kick: its last cycle with the ball
/// lying at the kick point.
pub(crate) struct KickPose<'a> {
    pub cycle: &'a TracedCycle,
    /// The trace's cycles before it.
    pub before: &'a [(usize, TracedCycle)],
    /// The trace's cycles after it.
    pub after: &'a [(usize, TracedCycle)],
    /// Its distance from the arc point a single shot starts it on, m.
    pub off_m: f64,
    /// Its axis's turn from that start's heading, either way, rad.
    pub turn_rad: f64,
}

/// Every series of `shots` traced; `each` is handed each kick but a series'
/// first with its shot's index, record and [`KickPose`]. The kicks with no
/// cycle where the ball lies at the kick point are counted, not handed on.
///
/// # Errors
/// Series of one shot (`flag` names the option that needs more); what
/// tracing or `each` returns.
pub(crate) fn each_kick(
    exp: &Experiment,
    shots: &[sim::Shot],
    series: &SeriesConfig,
    start: &sim::ArcStart,
    flag: &str,
    mut each: impl FnMut(usize, &ShotRecord, KickPose<'_>) -> Result<()>,
) -> Result<usize> {
    anyhow::ensure!(
        series.shots_per_series >= 2,
        "{flag} needs --series-len 2 or more: a series' first kick is not counted"
    );
    let mut not_found = 0;
    for first in (0..shots.len()).step_by(series.shots_per_series) {
        let trace = exp.trace_series(shots, series, first)?;
        for (k, record) in trace.records.iter().enumerate().skip(1) {
            let n = first + k;
            match kick_pose(&trace, shots, n, start) {
                Some(at) => each(n, record, at)?,
                None => not_found += 1,
            }
        }
    }
    Ok(not_found)
}

/// The keeper at the kick of shot `n` of `trace` against `start.for_shot`;
/// `None` when no cycle has the ball lying at the kick point.
fn kick_pose<'a>(
    trace: &'a SeriesTrace,
    shots: &[sim::Shot],
    n: usize,
    start: &sim::ArcStart,
) -> Option<KickPose<'a>> {
    let (index, (_, cycle)) = trace
        .cycles
        .iter()
        .enumerate()
        .rev()
        .find(|(_, (i, c))| *i == n && c.ball.distance(shots[n].start) < 1e-3)?;
    let arc = start.for_shot(&shots[n]);
    let turn = field::angle_difference(cycle.keeper.heading(), arc.heading()).abs();
    Some(KickPose {
        cycle,
        before: &trace.cycles[..index],
        after: &trace.cycles[index + 1..],
        off_m: cycle.keeper.position.distance(arc.position),
        turn_rad: turn.min(std::f64::consts::PI - turn),
    })
}

/// One line of `--at-kick`'s table: the kicks `of`, counted.
fn at_kick_line(label: &str, of: &[&AtKick]) -> String {
    let median = |f: &dyn Fn(&AtKick) -> f64| {
        let mut v: Vec<f64> = of.iter().map(|k| f(k)).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let count = |f: &dyn Fn(&AtKick) -> bool| of.iter().filter(|k| f(k)).count();
    format!(
        "{label:<12} {:>5} {:>5} {:>11} {:>8.2} m {:>9} {:>7.2} rad {:>12}",
        of.len(),
        count(&|k| k.goal),
        count(&|k| k.drive_goal),
        median(&|k| k.off_m),
        count(&|k| k.off_m > 0.1),
        median(&|k| k.turn_rad),
        count(&|k| k.turn_rad > 0.3)
    )
}

/// A traced shot: where it came from and went, its outcome, the bounds.
fn shot_line(n: usize, record: &ShotRecord) -> String {
    let shot = &record.shot;
    format!(
        "shot {n}: ({:.2}, {:.2}) -> x = {:.2} at {:.2} m/s: {:?} at {:.3} s; sensor bound {}, drive bound {}",
        shot.start.x,
        shot.start.y,
        shot.aim_x_m,
        shot.speed_mps,
        record.result.outcome,
        record.result.time_s,
        verdict(record.oracle_sensor),
        verdict(record.oracle_drive)
    )
}

/// The columns of [`cycle_line`].
fn cycle_header() -> String {
    format!(
        "{:>6} {:>7} {:>7} {:>7} {:>7} {:>7}  {:<16} {:<12} {:<9} {:>7} {:>7} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} kick",
        "t_s",
        "kx",
        "ky",
        "kphi",
        "bx",
        "by",
        "behaviour",
        "task",
        "track",
        "ex",
        "ey",
        "evx",
        "evy",
        "u",
        "w",
        "tx",
        "ty"
    )
}

/// One traced control cycle, goal frame.
fn cycle_line(to_goal: &field::Transform<field::World, field::Goal>, c: &TracedCycle) -> String {
    let t = &c.output.trace;
    let e = to_goal.point(t.ball.position);
    let v = t.ball.velocity.map(|v| to_goal.vector(v.velocity_mps));
    let target = t.target.map(|p| to_goal.point(p));
    format!(
        "{:6.3} {:7.3} {:7.3} {:7.3} {:7.3} {:7.3}  {:<16} {:<12} {:<9} {:7.3} {:7.3} {:>6} {:>6} {:6.2} {:6.2} {:>7} {:>7} {}",
        c.after_kick_s,
        c.keeper.position.x,
        c.keeper.position.y,
        c.keeper.heading(),
        c.ball.x,
        c.ball.y,
        t.behaviour.name(),
        t.task.name(),
        format!("{:?}", t.ball.status),
        e.x,
        e.y,
        v.map_or_else(String::new, |v| format!("{:.2}", v.x)),
        v.map_or_else(String::new, |v| format!("{:.2}", v.y)),
        c.output.twist.linear_mps,
        c.output.twist.angular_radps,
        target.map_or_else(String::new, |p| format!("{:.3}", p.x)),
        target.map_or_else(String::new, |p| format!("{:.3}", p.y)),
        if c.output.kick == messages::KickCommand::Kick {
            "KICK"
        } else {
            ""
        }
    )
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4}")).unwrap_or_default()
}

fn verdict(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "save",
        Some(false) => "goal",
        None => "no-threat",
    }
}

fn write_csv(path: &Path, records: &[ShotRecord]) -> Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record([
        "shot",
        "start_x",
        "start_y",
        "aim_x",
        "speed",
        "outcome",
        "time",
        "contact_x",
        "contact_y",
        "crossing_x",
        "oracle_body",
        "oracle_sensor",
        "oracle_drive",
    ])?;
    for (i, r) in records.iter().enumerate() {
        let outcome = serde_json::to_value(r.result.outcome)?
            .as_str()
            .unwrap_or("?")
            .to_string();
        w.write_record([
            i.to_string(),
            format!("{:.4}", r.shot.start.x),
            format!("{:.4}", r.shot.start.y),
            format!("{:.4}", r.shot.aim_x_m),
            format!("{:.4}", r.shot.speed_mps),
            outcome,
            format!("{:.3}", r.result.time_s),
            opt(r.result.contact.map(|c| c.x)),
            opt(r.result.contact.map(|c| c.y)),
            opt(r.result.crossing_x_m),
            verdict(r.oracle_body).to_string(),
            verdict(r.oracle_sensor).to_string(),
            verdict(r.oracle_drive).to_string(),
        ])?;
    }
    w.flush()?;
    Ok(())
}
