//! The `shootout` binary as a user meets it.

use std::process::Command;

fn shootout(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shootout"))
        .args(args)
        .output()
        .expect("binary runs")
}

#[test]
fn trajectory_default_settles_and_writes_csv_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let svg = dir.path().join("run.svg");
    let out = shootout(&[
        "trajectory",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    testsupport::assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("settling time:"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,x,y,phi,u,omega,r,theta,psi,V,tracking")
    );
    assert_eq!(lines.count(), 101, "10 s at 10 Hz plus the final state");
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("<svg") && svg_text.contains("settled after"));
    let png = dir.path().join("run.png");
    let out = shootout(&[
        "trajectory",
        "--law",
        "line",
        "--ball",
        "2,1",
        "--plot",
        png.to_str().unwrap(),
    ]);
    testsupport::assert_success(&out);
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
}

#[test]
fn bad_arguments_give_one_line_and_exit_code_2() {
    for args in [
        &["trajectory", "--start", "1,2"][..],
        &["trajectory", "--law", "spiral"],
        &["trajectory", "--ball", "nan,1"],
        &["trajectory", "--rate", "0"],
        &["trajectory", "--bogus"],
    ] {
        let out = shootout(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}

#[test]
fn a_series_option_without_series_is_refused_and_names_it() {
    // The default's own value too: the option is meaningless without --series.
    for opt in [
        &["--gap-s", "0.5"][..],
        &["--series-len", "10"],
        &["--ghost-rate", "0.1"],
        &["--ball-return-mps", "3"],
    ] {
        let args = [&["compare", "--set", "random", "--count", "1"][..], opt].concat();
        let out = shootout(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        // clap names the missing argument itself, not the option given.
        assert!(
            err.contains("not provided") && err.split_whitespace().any(|w| w == "--series"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn bad_config_or_plot_path_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("laws.toml");
    std::fs::write(&cfg, "[arc]\nradius_m = -1.0\n").unwrap();
    let out = shootout(&["trajectory", "--config", cfg.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("radius_m"));
    std::fs::write(&cfg, "[arc]\nradius = 1.0\n").unwrap();
    let out = shootout(&["trajectory", "--config", cfg.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown field"));
    let out = shootout(&["trajectory", "--plot", "/tmp/x.jpg"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains(".svg or .png"));
}

#[test]
fn sweep_writes_eighteen_rows_with_oracle_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("sweep.json");
    let plot = dir.path().join("sweep.svg");
    let out = shootout(&[
        "sweep",
        "--model",
        "scout",
        "--json",
        json.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    testsupport::assert_success(&out);
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    // The same sweep computed here through the library: every count must agree.
    let base = experiment::ExperimentConfig::scout_model(behaviour::GoalkeeperConfig::preset(
        behaviour::Preset::Report,
    ));
    let shots = sim::GridConfig::default().shots().unwrap();
    let expected =
        experiment::run_sweep(&base, &experiment::report_sweep(), &shots, &|| {}).unwrap();
    assert_eq!(rows.len(), expected.len());
    for (r, e) in rows.iter().zip(&expected) {
        let s = &r["summary"];
        for (key, want) in [
            ("shots", e.summary.shots),
            ("saves", e.summary.saves),
            ("goals", e.summary.goals),
            ("wides", e.summary.wides),
        ] {
            assert_eq!(s[key].as_u64(), Some(want as u64), "{key} of {:?}", e.label);
        }
        for (key, want) in [
            ("save_rate", e.summary.save_rate),
            ("oracle_sensor_rate", e.summary.oracle_sensor_rate),
        ] {
            let got = s[key].as_f64().unwrap();
            assert!((got - want).abs() < 1e-12, "{key}: {got} vs {want}");
        }
    }
    // The keepers differ between configurations (a sweep that ignored its
    // parameters would give one rate).
    let rates: Vec<f64> = expected.iter().map(|e| e.summary.save_rate).collect();
    assert!(
        rates.iter().any(|r| (r - rates[0]).abs() > 0.01),
        "{rates:?}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let first = format!("{:.1}%", 100.0 * expected[0].summary.save_rate);
    assert!(stdout.contains(&first), "{first} not in {stdout}");
    assert!(std::fs::read_to_string(&plot).unwrap().contains("test 3"));
}

#[test]
fn shots_and_compare_on_random_sets() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("shots.csv");
    let png = dir.path().join("shots.png");
    let out = shootout(&[
        "shots",
        "--set",
        "random",
        "--count",
        "40",
        "--speed-range",
        "2,10",
        "--keeper",
        "ours",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    testsupport::assert_success(&out);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 41);
    assert!(text.lines().skip(1).all(|l| {
        ["save", "goal", "wide", "stopped", "timeout"]
            .iter()
            .any(|o| l.contains(o))
    }));
    let json = dir.path().join("compare.json");
    let out = shootout(&[
        "compare",
        "--set",
        "random",
        "--count",
        "20",
        "--rate-hz",
        "30",
        "--json",
        json.to_str().unwrap(),
    ]);
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let keyed = |k: &str| {
        let found: Vec<_> = rows
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["key"] == k)
            .collect();
        assert_eq!(found.len(), 1, "one entry keyed {k}");
        found[0].clone()
    };
    assert_eq!(keyed("report")["summary"]["shots"], 20);
    // At 30 Hz our tracker knows a shot after one frame period plus the latency.
    let knowledge = keyed("ours")["knowledge_s"].as_f64().unwrap();
    assert!((knowledge - (1.0 / 30.0 + 0.1)).abs() < 1e-9, "{knowledge}");
    testsupport::assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("ours without latency compensation")
            && stdout.contains("report keeper, report model")
    );
    let out = shootout(&[
        "shots",
        "--set",
        "random",
        "--count",
        "5",
        "--speed-range",
        "4,2",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("speed_mps"));
}

#[test]
fn a_custom_body_polygon_is_used_and_a_concave_one_refused() {
    let dir = tempfile::tempdir().unwrap();
    let body = dir.path().join("body.toml");
    // A narrow 0.2 m square keeper saves less than the default 0.6 × 0.42 m stadium.
    std::fs::write(
        &body,
        "vertices_m = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]]\n",
    )
    .unwrap();
    let rate = |extra: &[&str]| {
        let mut args = vec![
            "shots", "--set", "random", "--count", "200", "--keeper", "ours",
        ];
        args.extend_from_slice(extra);
        let out = shootout(&args);
        testsupport::assert_success(&out);
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        let line = stdout.lines().nth(2).unwrap().to_string();
        line.split_whitespace()
            .nth(4)
            .unwrap()
            .trim_end_matches('%')
            .parse::<f64>()
            .unwrap()
    };
    let small = rate(&["--body", body.to_str().unwrap()]);
    let default = rate(&[]);
    assert!(small < default, "small body {small}% vs default {default}%");
    std::fs::write(&body, "vertices_m = [[0, 0], [1, 0], [0.2, 0.2], [0, 1]]\n").unwrap();
    let out = shootout(&["shots", "--body", body.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("convex"));
}

#[test]
fn a_traced_shot_ends_as_it_does_in_the_set() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("cell.csv");
    let cell = ["shots", "--keeper", "ours", "--cell", "4.5,5,0.6"];
    let out = shootout(&[&cell[..], &["--csv", csv.to_str().unwrap()]].concat());
    testsupport::assert_success(&out);
    let text = std::fs::read_to_string(&csv).unwrap();
    for n in ["125", "185", "300"] {
        let row = text
            .lines()
            .find(|l| l.starts_with(&format!("{n},")))
            .unwrap();
        let outcome = row.split(',').nth(5).unwrap();
        let out = shootout(&[&cell[..], &["--trace", n]].concat());
        testsupport::assert_success(&out);
        let stdout = String::from_utf8_lossy(&out.stdout);
        let mut lines = stdout.lines();
        let head = lines.next().unwrap();
        assert!(
            head.starts_with(&format!("shot {n}:"))
                && head.to_lowercase().contains(&format!(": {outcome} at")),
            "{head} vs {row}"
        );
        // A header, then one line per control cycle, in time order.
        let times: Vec<f64> = lines
            .skip(1)
            .map(|l| l.split_whitespace().next().unwrap().parse().unwrap())
            .collect();
        assert!(
            times.len() > 2 && times.windows(2).all(|w| w[0] < w[1]),
            "{stdout}"
        );
    }
    let out = shootout(&[&cell[..], &["--trace", "625"]].concat());
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("625 shots"));
}

#[test]
fn at_kick_counts_every_kick_but_a_series_first() {
    // Ten shots in series of five, 3 s apart: eight kicks find the keeper
    // where the last shot left it, and in 3 s it is back on its arc; with
    // the ball rolled back to its kick point too, every kick is found.
    let series = [
        "shots",
        "--keeper",
        "ours",
        "--set",
        "random",
        "--count",
        "10",
        "--series",
        "--series-len",
        "5",
        "--gap-s",
        "3",
        "--pre-kick-s",
        "0",
        "--at-kick",
    ];
    for rolled in [&[][..], &["--ball-return-mps", "3"]] {
        let out = shootout(&[&series[..], rolled].concat());
        testsupport::assert_success(&out);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("\n8 kicks (0 not found:"), "{stdout}");
        let all: Vec<&str> = stdout
            .lines()
            .find(|l| l.starts_with("all "))
            .unwrap()
            .split_whitespace()
            .collect();
        assert_eq!(all[1], "8", "{rolled:?}: {stdout}");
        let off_m: f64 = all[4].parse().unwrap();
        assert!(off_m < 0.1, "median {off_m} m off the arc point: {stdout}");
    }
    // A series of one shot has no kick to count: a named error, not a table of NaN.
    let mut one = series.to_vec();
    one[9] = "1";
    let out = shootout(&one);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--series-len 2 or more"), "{stderr}");
    // Without --series there is nothing to count; with a per-shot output it
    // would be ignored: refused.
    let out = shootout(&["shots", "--set", "random", "--count", "1", "--at-kick"]);
    assert_eq!(out.status.code(), Some(2));
    for other in [&["--trace", "3"][..], &["--losses"], &["--csv", "x.csv"]] {
        let out = shootout(&[&series[..], other].concat());
        assert_eq!(out.status.code(), Some(2), "{other:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("--at-kick"), "{other:?}: {stderr}");
    }
}

/// 60 random shots (2–12 m/s, blind) played in series of 10 at a gap, three
/// ways: printing a table (`table_args`), to a CSV, and each shot alone to a CSV.
struct SeriesAndAlone {
    _dir: tempfile::TempDir,
    gap_s: &'static str,
    table: String,
    series_csv: std::path::PathBuf,
    single_csv: std::path::PathBuf,
}

impl SeriesAndAlone {
    const SET: &'static str =
        "shots --keeper ours --set random --count 60 --speed-range 2,12 --pre-kick-s 0";

    fn play(gap_s: &'static str, table_args: &[&str]) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let mut runs = Self {
            series_csv: dir.path().join("series.csv"),
            single_csv: dir.path().join("single.csv"),
            _dir: dir,
            gap_s,
            table: String::new(),
        };
        let run = |args: &[&str]| {
            let out = shootout(args);
            testsupport::assert_success(&out);
            String::from_utf8_lossy(&out.stdout).into_owned()
        };
        let (series, set) = (runs.series_args(), Self::SET.split(' ').collect::<Vec<_>>());
        runs.table = run(&[&series[..], table_args].concat());
        run(&[&series[..], &["--csv", runs.series_csv.to_str().unwrap()]].concat());
        run(&[&set[..], &["--csv", runs.single_csv.to_str().unwrap()]].concat());
        runs
    }

    /// The set's arguments with the series options.
    fn series_args(&self) -> Vec<&'static str> {
        let mut args: Vec<&str> = Self::SET.split(' ').collect();
        args.extend(["--series", "--series-len", "10", "--gap-s", self.gap_s]);
        args
    }
}

#[test]
fn against_single_pairs_the_series_records_with_the_single_shots() {
    // The shots lost only in series and only alone, as `--against-single`
    // counts them, are those the two runs' CSVs pair up, and its table of
    // where the keeper stood splits the first count.
    let runs = SeriesAndAlone::play("1", &["--against-single"]);
    let (table, series_csv, single_csv) = (&runs.table, &runs.series_csv, &runs.single_csv);
    let goals = |path: &std::path::Path| -> Vec<bool> {
        let text = std::fs::read_to_string(path).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').nth(5) == Some("goal"))
            .collect()
    };
    let (in_series, alone) = (goals(series_csv), goals(single_csv));
    assert_eq!(in_series.len(), 60);
    // Each series' first shot starts the keeper on its arc, as alone: not counted.
    let pairs = || {
        in_series
            .iter()
            .zip(&alone)
            .enumerate()
            .filter(|(n, _)| n % 10 != 0)
            .map(|(_, p)| p)
    };
    let only_series = pairs().filter(|&(s, a)| *s && !*a).count();
    let only_alone = pairs().filter(|&(s, a)| !*s && *a).count();
    assert!(only_series > 0, "no shot to count: {table}");
    assert!(
        table.starts_with("54 kicks but each series' first (0 not found"),
        "{table}"
    );
    assert!(
        table.contains(&format!(
            "goals only in series {only_series}, only alone {only_alone}\n"
        )),
        "{only_series} / {only_alone}: {table}"
    );
    let cells: usize = table
        .lines()
        .filter(|l| {
            ["in place", "off only", "turned only", "off and turned"]
                .iter()
                .any(|p| l.starts_with(p))
        })
        .flat_map(|l| {
            l.split_whitespace()
                .rev()
                .take(2)
                .map(|x| x.parse::<usize>().unwrap())
                .collect::<Vec<_>>()
        })
        .sum();
    assert_eq!(cells, only_series, "{table}");
}

#[test]
fn gap_bounds_agree_with_the_runs_bounds_and_grow_when_told_earlier() {
    // `--gap-bounds`: its first row is the series run's own drive bound over
    // the kicks but each series' first, its last row told by the frames is
    // the single shots' drive bound over the same kicks (a single shot starts
    // on that arc pose at rest), and being told the shot when its ball
    // appears never saves fewer.
    let runs = SeriesAndAlone::play("0.5", &["--gap-bounds", "--stand-at", "0,0.3,0"]);
    let (table, series_csv, single_csv) = (&runs.table, &runs.series_csv, &runs.single_csv);
    // Saved and threatening kicks of a CSV's drive bound, series' firsts left out.
    let drive = |path: &std::path::Path| -> (usize, usize) {
        let text = std::fs::read_to_string(path).unwrap();
        let verdicts: Vec<&str> = text
            .lines()
            .skip(1)
            .enumerate()
            .filter(|(n, _)| n % 10 != 0)
            .filter_map(|(_, l)| l.split(',').nth(12))
            .filter(|v| !v.is_empty() && *v != "no-threat")
            .collect();
        (
            verdicts.iter().filter(|v| **v == "save").count(),
            verdicts.len(),
        )
    };
    // Each cell reads "S of T (P %)".
    let cells = |label: &str| -> Vec<(usize, usize)> {
        let line = table
            .lines()
            .find(|l| l.trim_start().starts_with(label))
            .unwrap_or_else(|| panic!("no row {label}: {table}"));
        let words: Vec<&str> = line.split_whitespace().collect();
        words
            .windows(3)
            .filter(|w| w[1] == "of")
            .map(|w| (w[0].parse().unwrap(), w[2].parse().unwrap()))
            .collect()
    };
    let (series_saved, threats) = drive(series_csv);
    assert!(threats > 20, "{table}");
    assert_eq!(
        cells("ours at the kick"),
        [(series_saved, threats)],
        "{table}"
    );
    assert_eq!(
        cells("on its arc for the next ball")[0],
        drive(single_csv),
        "{table}"
    );
    for label in [
        "where ours stood",
        "on its arc for the ball in play",
        "at the arc's middle",
        "on its arc for the next ball",
        "at (0, 0.3) m heading 0 rad",
    ] {
        let row = cells(label);
        assert_eq!(row.len(), 2, "{label}: {table}");
        assert!(
            row[1].0 >= row[0].0 && row[0].1 == threats,
            "{label}: {table}"
        );
    }
    // The rolled-back ball is in view before it lies at its kick point; a
    // body that carries its motion is not at rest where it stood.
    for (extra, says) in [
        (&["--ball-return-mps", "3"][..], "teleported ball"),
        (&["--carry-motion"], "at rest"),
        (&["--stand-at", "0,-0.5,0"], "off the field"),
    ] {
        let out = shootout(&[&runs.series_args()[..], &["--gap-bounds"], extra].concat());
        assert_eq!(out.status.code(), Some(1), "{extra:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(says), "{stderr}");
    }
}
