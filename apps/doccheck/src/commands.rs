//! Quoted commands re-run: `docs/checks.toml` lists, for a doc, a command it
//! quotes and the figures it quotes from that command's output. Each check
//! asserts the doc still quotes the command word for word, runs it (from the
//! repository's root, under a time limit), and compares every figure: a
//! pattern with one group over the output, another over the doc (which must
//! match exactly once), equal as text or, for numbers, to the doc's digits.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use regex::Regex;
use serde::Deserialize;

use crate::Finding;
use crate::markdown::Doc;

/// The manifest.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The checks, in order.
    #[serde(default, rename = "check")]
    pub checks: Vec<Check>,
}

/// One quoted command and its figures.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// The doc, relative to the docs folder (`README.md` is `../README.md`).
    pub doc: PathBuf,
    /// The command as the doc quotes it (white space folded).
    pub command: String,
    /// What is run instead, when the quoted command writes into the tree or
    /// needs a placeholder filled (default: the command); `$DOCCHECK_TMP` is a
    /// scratch folder for its files.
    #[serde(default)]
    pub run: Option<String>,
    /// Time limit, s (default 60: only commands under a minute are re-run).
    #[serde(default = "default_timeout_s")]
    pub timeout_s: f64,
    /// The figures.
    #[serde(default, rename = "figure")]
    pub figures: Vec<Figure>,
    /// Stretches of the doc quoted whole (tables of an example's output).
    #[serde(default, rename = "section")]
    pub sections: Vec<Section>,
}

/// A stretch of the doc that the output must hold line for line: the
/// non-blank lines after the line matching `from` and before the next line
/// matching `to`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Pattern of the line before the stretch (matching once in the doc).
    pub from: String,
    /// Pattern of the line after it.
    pub to: String,
}

/// One figure: where it stands in the output and in the doc.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Figure {
    /// Pattern over the output (stdout then stderr); group 1 is the figure.
    pub output: String,
    /// Pattern over the doc, matching once; group 1 is the quoted figure.
    pub doc: String,
}

const fn default_timeout_s() -> f64 {
    60.0
}

/// Longest time limit a check may ask for, s.
pub const MAX_TIMEOUT_S: f64 = 600.0;

/// Reads the manifest.
///
/// # Errors
/// The file cannot be read or parsed, or a limit is out of (0, 600] s.
pub fn read_manifest(path: &Path) -> Result<Manifest, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let m: Manifest = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    for c in &m.checks {
        if !(c.timeout_s > 0.0 && c.timeout_s <= MAX_TIMEOUT_S) {
            return Err(format!(
                "{}: `{}`: timeout_s = {} must be in (0, {MAX_TIMEOUT_S}] s",
                path.display(),
                c.command,
                c.timeout_s
            ));
        }
    }
    Ok(m)
}

fn fold(s: &str) -> String {
    s.replace("\\\n", " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// A figure of the doc against the output's: numbers to the doc's digits.
fn agrees(doc: &str, output: &str) -> bool {
    let clean = |s: &str| s.replace([',', '\u{202f}', ' '], "");
    let (d, o) = (clean(doc), clean(output));
    match (d.parse::<f64>(), o.parse::<f64>()) {
        (Ok(dv), Ok(ov)) => {
            let digits = d.split_once('.').map_or(0, |(_, f)| f.len());
            let scale = 10f64.powi(i32::try_from(digits).unwrap_or(0));
            ((ov * scale).round() - dv * scale).abs() < 1e-6
        }
        _ => d == o,
    }
}

/// The doc side of a check: the command is quoted and every figure's doc
/// pattern matches once (no run needed).
#[must_use]
pub fn check_quotes(check: &Check, doc: &Doc) -> Vec<Finding> {
    let mut out = Vec::new();
    if !fold(&doc.text).contains(&fold(&check.command)) {
        out.push(Finding::at(
            doc,
            0,
            format!("no longer quotes `{}` (docs/checks.toml)", check.command),
        ));
    }
    for f in &check.figures {
        match Regex::new(&f.doc) {
            Err(e) => out.push(Finding::at(doc, 0, format!("bad pattern {:?}: {e}", f.doc))),
            Ok(re) => {
                let n = re.find_iter(&doc.text).count();
                if n != 1 {
                    out.push(Finding::at(
                        doc,
                        0,
                        format!(
                            "the pattern {:?} of `{}` matches {n} times, not once",
                            f.doc, check.command
                        ),
                    ));
                }
            }
        }
    }
    for sec in &check.sections {
        if let Err(e) = section_lines(sec, doc) {
            out.push(Finding::at(doc, 0, format!("`{}`: {e}", check.command)));
        }
    }
    out
}

/// The quoted lines of a section, with their line numbers.
fn section_lines<'d>(sec: &Section, doc: &'d Doc) -> Result<Vec<(usize, &'d str)>, String> {
    let (from, to) = Regex::new(&sec.from)
        .and_then(|f| Regex::new(&sec.to).map(|t| (f, t)))
        .map_err(|e| format!("bad section pattern: {e}"))?;
    let lines: Vec<&str> = doc.text.lines().collect();
    let starts: Vec<usize> = (0..lines.len())
        .filter(|&i| from.is_match(lines[i]))
        .collect();
    let [start] = starts[..] else {
        return Err(format!(
            "the section start {:?} matches {} lines, not one",
            sec.from,
            starts.len()
        ));
    };
    let quoted: Vec<(usize, &str)> = lines[start + 1..]
        .iter()
        .enumerate()
        .take_while(|(_, l)| !to.is_match(l))
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| (start + i + 2, l.trim()))
        .collect();
    if quoted.is_empty() {
        return Err(format!("the section after {:?} is empty", sec.from));
    }
    Ok(quoted)
}

/// Compares the figures of one run's output with the doc's.
#[must_use]
pub fn compare(check: &Check, doc: &Doc, output: &str) -> Vec<Finding> {
    let mut out = Vec::new();
    for f in &check.figures {
        let (Ok(o), Ok(d)) = (Regex::new(&f.output), Regex::new(&f.doc)) else {
            out.push(Finding::at(
                doc,
                0,
                format!("bad pattern in `{}`", check.command),
            ));
            continue;
        };
        let Some(dc) = d.captures(&doc.text) else {
            continue; // reported by check_quotes
        };
        let line = dc.get(0).map_or(0, |m| doc.line_of(m.start()));
        let quoted = dc.get(1).map_or("", |m| m.as_str());
        match o.captures(output).and_then(|c| c.get(1)) {
            None => out.push(Finding::at(
                doc,
                line,
                format!(
                    "`{}` printed nothing matching {:?}",
                    check.command, f.output
                ),
            )),
            Some(m) if !agrees(quoted, m.as_str()) => out.push(Finding::at(
                doc,
                line,
                format!(
                    "quotes {quoted} from `{}`, which now gives {}",
                    check.command,
                    m.as_str()
                ),
            )),
            Some(_) => {}
        }
    }
    let printed: std::collections::HashSet<&str> = output.lines().map(str::trim).collect();
    for sec in &check.sections {
        for (line, quoted) in section_lines(sec, doc).unwrap_or_default() {
            if !printed.contains(quoted) {
                out.push(Finding::at(
                    doc,
                    line,
                    format!(
                        "`{}` no longer prints this line of the doc: {quoted}",
                        check.command
                    ),
                ));
            }
        }
    }
    out
}

/// A `cargo run` that doccheck builds with the others and runs as its binary:
/// only `--release`, `-p P`, `--bin B` and `--example E` (no `--bin` nor
/// `--example`: the binary named as the package).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CargoRun {
    /// `--release`.
    pub release: bool,
    /// `-p`.
    pub package: String,
    /// The binary, or the example when `example`.
    pub target: String,
    /// `--example`.
    pub example: bool,
}

impl CargoRun {
    /// Parses the options between `cargo run` and ` -- `; `None` for any other option.
    #[must_use]
    pub fn parse(options: &str) -> Option<Self> {
        let words = shlex::split(options)?;
        let (mut release, mut package, mut bin, mut example) = (false, None, None, None);
        let mut it = words.iter();
        while let Some(w) = it.next() {
            match w.as_str() {
                "--release" => release = true,
                "-p" | "--package" => package = Some(it.next()?.clone()),
                "--bin" => bin = Some(it.next()?.clone()),
                "--example" => example = Some(it.next()?.clone()),
                _ => return None,
            }
        }
        let package = package?;
        match (bin, example) {
            (Some(_), Some(_)) => None,
            (None, Some(e)) => Some(Self {
                release,
                package,
                target: e,
                example: true,
            }),
            (b, None) => Some(Self {
                release,
                target: b.unwrap_or_else(|| package.clone()),
                package,
                example: false,
            }),
        }
    }

    /// Where cargo puts the binary under `target_dir`.
    #[must_use]
    pub fn exe(&self, target_dir: &Path) -> PathBuf {
        let dir = target_dir.join(if self.release { "release" } else { "debug" });
        if self.example {
            dir.join("examples").join(&self.target)
        } else {
            dir.join(&self.target)
        }
    }
}

/// Each `cargo SUB` of a command (`sub` is `run`, `test`, …): where its
/// options stand (up to ` -- ` or the next `&`, `;`, `|`, trimmed), and the
/// text span from `cargo SUB` to just after ` -- ` (or to the options' end).
fn cargo_calls(cmd: &str, sub: &str) -> Vec<(Range<usize>, Range<usize>)> {
    let head = format!("cargo {sub} ");
    let mut out = Vec::new();
    for (start, _) in cmd.match_indices(&head) {
        let from = start + head.len();
        let rest = &cmd[from..];
        let stop = rest.find(['&', ';', '|']).unwrap_or(rest.len());
        let (options, len) = match rest[..stop].find(" -- ") {
            Some(i) => (&rest[..i], i + " -- ".len()),
            None => (rest[..stop].trim_end(), rest[..stop].trim_end().len()),
        };
        let lead = options.len() - options.trim_start().len();
        let options = from + lead..from + options.trim_end().len();
        out.push((options, start..from + len));
    }
    out
}

/// Each `cargo run` of a command: its options and its span ([`cargo_calls`]).
fn cargo_runs(cmd: &str) -> Vec<(&str, Range<usize>)> {
    cargo_calls(cmd, "run")
        .into_iter()
        .map(|(options, span)| (&cmd[options], span))
        .collect()
}

/// The command with `--release` taken out of each `cargo run`, `cargo test`
/// and `cargo build` (their options, up to ` -- ` or the next `&`, `;`, `|`):
/// `doccheck --run --dev` runs the docs' commands in the dev profile the test
/// suite has built, not in a release build of the whole tree of its own (about
/// five minutes from an empty target dir on two cores). Their figures do not
/// depend on the profile: Rust neither reorders nor fuses float operations at
/// any optimisation level, and a figure that differed would fail its check.
#[must_use]
pub fn in_dev_profile(cmd: &str) -> String {
    let mut cut: Vec<Range<usize>> = Vec::new();
    for sub in ["run", "test", "build"] {
        for (options, _) in cargo_calls(cmd, sub) {
            // Each `--release` word with the blank before it.
            let mut at = options.start;
            for word in cmd[options].split(' ') {
                if word == "--release" {
                    cut.push(at - 1..at + word.len());
                }
                at += word.len() + 1;
            }
        }
    }
    cut.sort_by_key(|r| r.start);
    let mut out = String::new();
    let mut at = 0;
    for r in cut {
        out.push_str(&cmd[at..r.start]);
        at = r.end;
    }
    out.push_str(&cmd[at..]);
    out
}

/// The builds the checks' commands need, run once before the timed checks so a
/// limit times the command, not a build. The `cargo run`s [`CargoRun`] parses
/// are built in one `cargo build` per profile — `--release` with their packages
/// and targets, the dev profile as the workspace's bins and examples —: one
/// feature resolution for all of them, so the tree is compiled once (separate
/// `cargo build -p` calls each resolve their own features and rebuild most of
/// it); every other
/// `cargo run OPTIONS` becomes its own `cargo build OPTIONS`, once.
#[must_use]
pub fn builds(checks: &[Check]) -> Vec<String> {
    let mut shared: Vec<CargoRun> = Vec::new();
    let mut own: Vec<String> = Vec::new();
    for c in checks {
        for (options, _) in cargo_runs(c.run.as_deref().unwrap_or(&c.command)) {
            match CargoRun::parse(options) {
                Some(r) if !shared.contains(&r) => shared.push(r),
                Some(_) => {}
                None => {
                    let build = format!("cargo build {options}");
                    if !own.contains(&build) {
                        own.push(build);
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    for release in [true, false] {
        let runs: Vec<&CargoRun> = shared.iter().filter(|r| r.release == release).collect();
        if runs.is_empty() {
            continue;
        }
        if !release {
            // The dev profile's: `cargo test --workspace`'s feature resolution,
            // so after the tests it compiles nothing (the packages listed alone
            // resolved their own features and recompiled 80 s of the tree).
            out.push("cargo build --workspace --bins --examples".into());
            continue;
        }
        let mut words = vec!["cargo build --release".to_string()];
        let mut packages: Vec<&str> = runs.iter().map(|r| r.package.as_str()).collect();
        packages.sort_unstable();
        packages.dedup();
        words.extend(packages.iter().map(|p| format!("-p {p}")));
        for r in &runs {
            let kind = if r.example { "--example" } else { "--bin" };
            words.push(format!("{kind} {}", r.target));
        }
        out.push(words.join(" "));
    }
    out.extend(own);
    out
}

/// The command a check runs, with each `cargo run` that [`CargoRun`] parses
/// replaced by its binary under `target_dir`, built by [`builds`]: the same
/// program on the same arguments, without cargo resolving its features again.
#[must_use]
pub fn direct(cmd: &str, target_dir: &Path) -> String {
    let mut out = String::new();
    let mut at = 0;
    for (options, span) in cargo_runs(cmd) {
        let Some(r) = CargoRun::parse(options) else {
            continue;
        };
        let exe = r.exe(target_dir).display().to_string();
        out.push_str(&cmd[at..span.start]);
        out.push_str(&shlex::try_quote(&exe).map_or(exe.clone(), |q| q.into_owned()));
        if span.end < cmd.len() && cmd[..span.end].ends_with(" -- ") {
            out.push(' ');
        }
        at = span.end;
    }
    out.push_str(&cmd[at..]);
    out
}

/// Cargo's target dir for the workspace at `root` (`cargo metadata`: it
/// honours `CARGO_TARGET_DIR` and the config).
///
/// # Errors
/// Cargo does not run or prints no target dir.
pub fn target_dir(root: &Path) -> Result<PathBuf, String> {
    let out = Command::new("cargo")
        .args(["metadata", "--no-deps", "--format-version", "1"])
        .current_dir(root)
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cargo metadata does not start: {e}"))?;
    if !out.status.success() {
        return Err(format!("cargo metadata failed ({})", out.status));
    }
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("cargo metadata printed no JSON: {e}"))?;
    meta.get("target_directory")
        .and_then(serde_json::Value::as_str)
        .map(PathBuf::from)
        .ok_or_else(|| "cargo metadata names no target_directory".to_string())
}

/// A check that only runs `command` (a build), under the longest limit.
#[must_use]
pub fn build_check(command: &str) -> Check {
    Check {
        doc: PathBuf::new(),
        command: command.to_string(),
        run: None,
        timeout_s: MAX_TIMEOUT_S,
        figures: Vec::new(),
        sections: Vec::new(),
    }
}

/// Runs a check's command from `root` through `sh -c`, stdout then stderr;
/// `$DOCCHECK_TMP` names a scratch folder removed afterwards.
///
/// # Errors
/// It cannot start, fails, or runs past its limit (then it is killed).
pub fn run(check: &Check, root: &Path) -> Result<String, String> {
    let cmd = check.run.as_deref().unwrap_or(&check.command);
    // A scratch folder for what a command writes (`$DOCCHECK_TMP/fig.png`).
    let scratch = tempfile::tempdir().map_err(|e| format!("no scratch folder: {e}"))?;
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(cmd)
        .current_dir(root)
        .env("CARGO_TERM_COLOR", "never")
        .env("DOCCHECK_TMP", scratch.path())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("`{cmd}` does not start: {e}"))?;
    let limit = Duration::from_secs_f64(check.timeout_s);
    let started = Instant::now();
    // Read both pipes on threads so a chatty command never blocks on a full pipe.
    let mut stdout = child.stdout.take();
    let mut stderr = child.stderr.take();
    let out = std::thread::spawn(move || read_all(stdout.as_mut()));
    let err = std::thread::spawn(move || read_all(stderr.as_mut()));
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) if started.elapsed() > limit => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("`{cmd}` ran past its {} s limit", check.timeout_s));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => return Err(format!("`{cmd}`: {e}")),
        }
    };
    let text = format!(
        "{}\n{}",
        out.join().unwrap_or_default(),
        err.join().unwrap_or_default()
    );
    if status.success() {
        Ok(text)
    } else {
        let tail: Vec<&str> = text.lines().rev().take(5).collect();
        Err(format!("`{cmd}` failed ({status}): {}", tail.join(" | ")))
    }
}

fn read_all(pipe: Option<&mut impl std::io::Read>) -> String {
    let mut s = String::new();
    if let Some(p) = pipe {
        let _ = p.read_to_string(&mut s);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(figure_doc: &str) -> Check {
        Check {
            doc: "x.md".into(),
            command: "echo saves 614 rate 99.36".into(),
            run: None,
            timeout_s: 10.0,
            figures: vec![Figure {
                output: r"rate ([0-9.]+)".into(),
                doc: figure_doc.into(),
            }],
            sections: Vec::new(),
        }
    }

    #[test]
    fn a_figure_agrees_to_the_docs_digits_and_a_drifted_one_is_found() {
        let doc = Doc::from_text(
            "x.md",
            "Run `echo saves 614 rate 99.36`:\nthe rate is 99.4 %.\nOld: 98.1 %.\n",
        );
        let root = std::env::temp_dir();
        let good = check(r"the rate is ([0-9.]+) %");
        assert!(check_quotes(&good, &doc).is_empty());
        let out = run(&good, &root).expect("echo runs");
        assert!(compare(&good, &doc, &out).is_empty());
        let stale = check(r"Old: ([0-9.]+) %");
        let found = compare(&stale, &doc, &out);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].line, 3);
        assert!(found[0].message.contains("quotes 98.1"), "{}", found[0]);
    }

    #[test]
    fn a_quoted_table_must_be_printed_line_for_line() {
        let doc = Doc::from_text("x.md", "Output:\n\n| a | 1 |\n| b | 2 |\n\nAfter.\n");
        let c = Check {
            figures: Vec::new(),
            sections: vec![Section {
                from: "^Output:".into(),
                to: "^After".into(),
            }],
            ..check("x")
        };
        assert!(
            check_quotes(&c, &doc).len() == 1,
            "the command is not quoted, the section is fine"
        );
        assert!(compare(&c, &doc, "| a | 1 |\n| b | 2 |\n").is_empty());
        let found = compare(&c, &doc, "| a | 1 |\n| b | 3 |\n");
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].line, 4);
    }

    #[test]
    fn the_cargo_runs_are_built_together_once_before_the_timed_runs() {
        let a = Check {
            run: Some("cargo run --release -p goalkeeper -- --record $X && stat $X".into()),
            ..check("x")
        };
        let b = Check {
            command: "cargo run --release -p goalkeeper -- team-ball".into(),
            ..check("x")
        };
        let c = Check {
            command: "cargo run --release -p behaviour --example coverage".into(),
            ..check("x")
        };
        let d = Check {
            command:
                "cargo run -p replay --bin venue-trial -- --frames 1; cargo run --features f -p x"
                    .into(),
            ..check("x")
        };
        assert_eq!(
            builds(&[a, b, c, d]),
            vec![
                "cargo build --release -p behaviour -p goalkeeper --bin goalkeeper --example coverage"
                    .to_string(),
                "cargo build --workspace --bins --examples".to_string(),
                "cargo build --features f -p x".to_string(),
            ]
        );
    }

    #[test]
    fn a_cargo_run_becomes_its_binary_and_any_other_option_stays_with_cargo() {
        let t = Path::new("/t");
        assert_eq!(
            direct(
                "cargo run --release -p goalkeeper -- --record $X && stat $X",
                t
            ),
            "/t/release/goalkeeper --record $X && stat $X"
        );
        assert_eq!(
            direct("cargo run --release -p goalkeeper", t),
            "/t/release/goalkeeper"
        );
        assert_eq!(
            direct("cargo run -p cycle --example tracker_compare | head", t),
            "/t/debug/examples/tracker_compare | head"
        );
        let kept = "cargo run --features f -p x -- a";
        assert_eq!(direct(kept, t), kept);
        assert_eq!(
            direct(
                "cargo run --release -p replay --bin venue-trial -- --seeds 1..2",
                Path::new("/a b")
            ),
            "'/a b/release/venue-trial' --seeds 1..2"
        );
        assert_eq!(CargoRun::parse("-p x --bin a --example b"), None);
        assert_eq!(CargoRun::parse("--release"), None);
    }

    #[test]
    fn the_dev_profile_drops_release_from_cargo_s_options_only() {
        assert_eq!(
            in_dev_profile("cargo run --release -p goalkeeper -- --release x && stat x"),
            "cargo run -p goalkeeper -- --release x && stat x"
        );
        assert_eq!(
            in_dev_profile(
                "cargo test --release -p frontvision --test rendered -- --nocapture; cargo build --release"
            ),
            "cargo test -p frontvision --test rendered -- --nocapture; cargo build"
        );
        let kept = "cargo run -p x --release-notes | grep --release";
        assert_eq!(in_dev_profile(kept), kept);
        assert_eq!(
            direct(
                &in_dev_profile("cargo run --release -p shootout -- sweep"),
                Path::new("/t")
            ),
            "/t/debug/shootout sweep"
        );
    }

    #[test]
    fn an_unquoted_command_an_ambiguous_pattern_and_a_slow_command_are_found() {
        let doc = Doc::from_text("x.md", "rate 1 %, rate 2 %\n");
        let c = check(r"rate ([0-9]) %");
        assert_eq!(check_quotes(&c, &doc).len(), 2);
        let slow = Check {
            command: "sleep 5".into(),
            timeout_s: 0.2,
            ..check("x")
        };
        assert!(run(&slow, &std::env::temp_dir()).is_err_and(|e| e.contains("limit")));
    }
}
