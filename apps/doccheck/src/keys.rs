//! Configuration keys the docs name.
//!
//! - A dotted key in a code span (`sim.camera.latency_jitter_s`, or relative to
//!   the keeper's table: `improvements.hold_for_tentative`) must exist.
//! - Where the doc states its default — `` `key` (default 1 s) ``,
//!   `` `key`, default 12 m/s ``, `` `key` (200) `` — the program's default
//!   must be that value.
//! - `--set key=DEFAULT` must be accepted and leave the configuration equal to
//!   the built-in one (an override of one key changes that key only).
//! - A span `key = value` and every `--set` of a quoted goalkeeper command must
//!   be accepted (a command's overrides and flags are loaded together).

use std::path::Path;
use std::sync::LazyLock;

use regex::Regex;

use crate::Finding;
use crate::markdown::{Doc, Span};

/// The program's configuration, loaded as `goalkeeper --config FILE --set …` does.
///
/// # Errors
/// The loader's message.
pub fn load_config(
    file: Option<&Path>,
    overrides: &[String],
) -> Result<runtime::config::Config, String> {
    try_config(file, overrides).map_err(|(_, e)| e)
}

/// As [`load_config`], telling a value the loader cannot read (`false`: an
/// unknown key, a wrong type) from one it reads and refuses (`true`: out of
/// range, or at odds with another setting).
fn try_config(
    file: Option<&Path>,
    overrides: &[String],
) -> Result<runtime::config::Config, (bool, String)> {
    runtime::config::Config::load(file, overrides).map_err(|e| {
        (
            matches!(e, runtime::config::ConfigError::Invalid { .. }),
            e.to_string(),
        )
    })
}

/// The built-in configuration as one TOML table (the keeper's under `keeper`).
///
/// # Errors
/// A configuration that does not serialize.
pub fn default_tree() -> Result<toml::Table, String> {
    let c = load_config(None, &[])?;
    let mut t = toml::Table::try_from(&c.robot).map_err(|e| e.to_string())?;
    let k = toml::Table::try_from(c.keeper).map_err(|e| e.to_string())?;
    t.insert("keeper".into(), toml::Value::Table(k));
    Ok(t)
}

/// File endings that make a dotted span a file name, not a key.
const FILE_ENDINGS: &[&str] = &[
    "rs", "toml", "csv", "md", "js", "css", "html", "png", "svg", "gkrec", "json", "txt", "lock",
    "sh", "pde", "java",
];

static KEY: LazyLock<Regex> = LazyLock::new(|| {
    Regex::new(r"^[a-z_][a-z0-9_]*(\.[a-z_][a-z0-9_]*)+$").expect("a valid pattern")
});
static ASSIGNMENT: LazyLock<Regex> = LazyLock::new(|| {
    Regex::new(r"^([a-z_][a-z0-9_]*(?:\.[a-z_][a-z0-9_]*)*)\s*=\s*(\S.*)$")
        .expect("a valid pattern")
});
/// Prose saying the assignment before it is refused.
static REFUSED: LazyLock<Regex> = LazyLock::new(|| {
    Regex::new(r"^\s*(?:is|are)\s+(?:refused|rejected)").expect("a valid pattern")
});
/// A value with a placeholder (`LAPTOP_IP:5140`, `...`).
static PLACEHOLDER: LazyLock<Regex> =
    LazyLock::new(|| Regex::new(r"[A-Z]{3,}|\.\.\.").expect("a valid pattern"));
static WORD: LazyLock<Regex> =
    LazyLock::new(|| Regex::new(r"^[a-z_][a-z0-9_]*$").expect("a valid pattern"));
/// `(default V…`, `, default V…`, or `(NUMBER UNIT)`.
static STATED: LazyLock<Regex> = LazyLock::new(|| {
    Regex::new(r"^\s*(?:\(default\s+|,\s*default\s+)(?P<v>`[^`]*`|[^\s),;]+)|^\s*\((?P<n>-?[0-9][0-9.]*(?:e-?[0-9]+)?)\s*[a-zA-Zµ°%/]*\)")
        .expect("a valid pattern")
});

/// Where `key` leads in `tree`.
#[derive(Clone, Debug, PartialEq)]
enum Lookup {
    /// A value of the default configuration.
    Value(toml::Value),
    /// Not in the defaults; the loader knows it (an optional key).
    Optional,
    /// No such key.
    Missing,
}

fn lookup(tree: &toml::Table, key: &str) -> Lookup {
    let mut t = tree;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        match t.get(*p) {
            Some(toml::Value::Table(inner)) if i + 1 < parts.len() => t = inner,
            Some(v) if i + 1 == parts.len() => return Lookup::Value(v.clone()),
            // A leaf on the way: nothing below it.
            Some(_) => return Lookup::Missing,
            None => return probe(key),
        }
    }
    Lookup::Missing
}

/// A key absent from the defaults (an `Option` left out): the loader tells an
/// unknown key ("unknown field") from a known one given a wrong value.
fn probe(key: &str) -> Lookup {
    match load_config(None, &[format!("{key}=\"\\u0001doccheck\"")]) {
        Ok(_) => Lookup::Optional,
        Err(e)
            if key
                .split('.')
                .any(|p| e.contains(&format!("unknown field `{p}`"))) =>
        {
            Lookup::Missing
        }
        Err(_) => Lookup::Optional,
    }
}

/// The key as the configuration spells it: as written, or relative to `keeper`.
fn resolve(tree: &toml::Table, key: &str) -> Option<(String, Lookup)> {
    [key.to_string(), format!("keeper.{key}")]
        .into_iter()
        .map(|k| {
            let l = lookup(tree, &k);
            (k, l)
        })
        .find(|(_, l)| *l != Lookup::Missing)
}

fn is_file_name(code: &str) -> bool {
    code.rsplit('.')
        .next()
        .is_some_and(|e| FILE_ENDINGS.contains(&e))
}

/// The value a doc states as the default after a span, as TOML.
fn stated_default(after: &str) -> Option<String> {
    let c = STATED.captures(after)?;
    if let Some(n) = c.name("n") {
        return Some(n.as_str().trim_end_matches('.').to_string());
    }
    let v = c.name("v")?.as_str().trim_matches('`');
    Some(match v {
        "on" => "true".into(),
        "off" => "false".into(),
        _ if v.starts_with('"') || v.parse::<f64>().is_ok() || v == "true" || v == "false" => {
            v.trim_end_matches('.').to_string()
        }
        _ => format!("{v:?}"),
    })
}

/// Whether the doc's value is the default's (a number to the doc's digits).
fn same_value(doc: &str, default: &toml::Value) -> bool {
    match default {
        toml::Value::Integer(i) => doc.parse::<f64>().is_ok_and(|d| d == *i as f64),
        toml::Value::Float(f) => doc.parse::<f64>().is_ok_and(|d| {
            let digits = doc.split_once('.').map_or(0, |(_, frac)| frac.len());
            let scale = 10f64.powi(i32::try_from(digits).unwrap_or(0));
            ((f * scale).round() - d * scale).abs() < 1e-6
        }),
        toml::Value::Boolean(b) => doc == b.to_string(),
        toml::Value::String(s) => doc.trim_matches('"') == s,
        _ => false,
    }
}

/// The default as a `--set` value, in the doc's spelling where it states one.
fn set_literal(stated: Option<&str>, default: &toml::Value) -> String {
    match (stated, default) {
        (Some(s), toml::Value::Float(_)) if !s.contains('.') && !s.contains('e') => {
            format!("{s}.0")
        }
        (Some(s), toml::Value::String(_)) => format!("{:?}", s.trim_matches('"')),
        (Some(s), _) => s.to_string(),
        (None, v) => v.to_string(),
    }
}

/// A span `key = value`: the loader reads it (another setting may still
/// refuse it in context). Quoted with its error — `` `key = value: reason` `` —
/// it must be refused for that reason; followed by "is refused" it may be
/// refused (or only later, at start-up: a key file is read then).
fn check_assignment(
    doc: &Doc,
    span: &Span,
    tree: &toml::Table,
    key: &str,
    value: &str,
) -> Option<Finding> {
    let (value, reason) = match value.split_once(": ") {
        Some((v, r)) => (v, Some(r)),
        None => (value, None),
    };
    let said_refused = reason.is_some() || REFUSED.is_match(&span.after);
    if PLACEHOLDER.is_match(value) {
        return None;
    }
    let resolved = resolve(tree, key);
    if resolved.is_none() && !key.contains('.') {
        // A lone word may be a variable, a field, another program's option.
        return None;
    }
    let Some((full, _)) = resolved else {
        return Some(Finding::at(
            doc,
            span.line,
            format!("`{key}` is no configuration key"),
        ));
    };
    let at = |m: String| Some(Finding::at(doc, span.line, m));
    match (try_config(None, &[format!("{full}={value}")]), said_refused) {
        (Ok(_), true) if reason.is_some() => at(format!(
            "`{key} = {value}` is quoted with an error, but it is accepted"
        )),
        (Err((_, e)), true) if reason.is_some_and(|r| !e.contains(r)) => at(format!(
            "`{key} = {value}` is refused with another message: {e}"
        )),
        (Err((false, e)), false) => at(format!("`{key} = {value}` is refused: {e}")),
        _ => None,
    }
}

/// Every key the spans of `doc` name.
#[must_use]
pub fn check_spans(doc: &Doc, tree: &toml::Table) -> Vec<Finding> {
    let default = load_config(None, &[]);
    let mut out = Vec::new();
    for span in doc.spans() {
        if let Some(c) = ASSIGNMENT.captures(&span.code) {
            out.extend(check_assignment(doc, &span, tree, &c[1], &c[2]));
            continue;
        }
        if WORD.is_match(&span.code) {
            // A single word is a key only where it is a top-level setting; it
            // is not looked for elsewhere (a word may be anything), but the
            // default it is said to have is checked.
            if !matches!(tree.get(&span.code), Some(v) if !v.is_table()) {
                continue;
            }
        } else if !KEY.is_match(&span.code) || is_file_name(&span.code) {
            continue;
        }
        let Some((full, found)) = resolve(tree, &span.code) else {
            out.push(Finding::at(
                doc,
                span.line,
                format!("`{}` is no configuration key", span.code),
            ));
            continue;
        };
        let Lookup::Value(value) = found else {
            continue;
        };
        let stated = stated_default(&span.after);
        if let Some(s) = &stated
            && !same_value(s, &value)
        {
            out.push(Finding::at(
                doc,
                span.line,
                format!("`{full}`: the doc says the default is {s}, the program's is {value}"),
            ));
            continue;
        }
        if !value.is_table() && !value.is_array() {
            let set = format!("{full}={}", set_literal(stated.as_deref(), &value));
            match load_config(None, std::slice::from_ref(&set)) {
                Err(e) => out.push(Finding::at(
                    doc,
                    span.line,
                    format!("`--set {set}` is refused: {e}"),
                )),
                Ok(c) if default.as_ref().is_ok_and(|d| *d != c) => out.push(Finding::at(
                    doc,
                    span.line,
                    format!("`--set {set}` (the default) changes other settings"),
                )),
                Ok(_) => {}
            }
        }
    }
    out
}

/// The overrides of one quoted goalkeeper command (its `--set`s and the named
/// flags that are settings), or `None` when it runs another program.
#[must_use]
pub fn command_overrides(words: &[String]) -> Option<Vec<String>> {
    let is_keeper = words
        .windows(2)
        .any(|w| w[0] == "-p" && w[1] == "goalkeeper")
        || words.first().is_some_and(|w| w == "goalkeeper");
    if !is_keeper {
        return None;
    }
    // Only the program's own arguments (after `--` under cargo), not a subcommand's.
    let args: Vec<&String> = match words.iter().position(|w| w == "--") {
        Some(i) => words[i + 1..].iter().collect(),
        None if words.first().is_some_and(|w| w == "goalkeeper") => words[1..].iter().collect(),
        None => Vec::new(),
    };
    if args.first().is_some_and(|a| !a.starts_with('-')) {
        return Some(Vec::new());
    }
    let mut out = Vec::new();
    let mut it = args.into_iter().peekable();
    while let Some(a) = it.next() {
        let mut value = |key: &str, quote: bool| {
            it.next().map(|v| {
                if quote {
                    format!("{key}={v:?}")
                } else {
                    format!("{key}={v}")
                }
            })
        };
        let o = match a.as_str() {
            "--set" => it.next().cloned(),
            s if s.starts_with("--set=") => Some(s["--set=".len()..].to_string()),
            "--backend" => value("backend", true),
            "--port" => value("port", true),
            "--camera" => value("camera", true),
            "--refbox" => value("refbox.address", true),
            "--shots" => value("shots.limit", false),
            "--record" => value("record", true),
            "--real-time" => Some("sim.pace=\"real_time\"".into()),
            _ => None,
        };
        out.extend(o);
    }
    Some(out)
}

/// Splits a quoted block or span into commands: continuation lines joined,
/// `&&`, `;` and `|` separate, `#` comments dropped, placeholders like `...`
/// left to the loader.
#[must_use]
pub fn commands(text: &str) -> Vec<Vec<String>> {
    let joined = text.replace("\\\n", " ");
    let mut out = Vec::new();
    for line in joined.lines() {
        let line = line.split(" #").next().unwrap_or("").trim();
        if line.starts_with('#') {
            continue;
        }
        for part in line
            .split("&&")
            .flat_map(|p| p.split(';'))
            .flat_map(|p| p.split(" | "))
        {
            if let Some(words) = shlex::split(part.trim().trim_end_matches('&'))
                && !words.is_empty()
            {
                // Leading environment assignments (`KEY=... cargo run`).
                let start = words
                    .iter()
                    .position(|w| !w.contains('=') || w.starts_with('-'))
                    .unwrap_or(words.len());
                out.push(words[start..].to_vec());
            }
        }
    }
    out
}

/// Every `--set` of the goalkeeper commands `doc` quotes.
#[must_use]
pub fn check_commands(doc: &Doc) -> Vec<Finding> {
    let quoted = doc
        .blocks()
        .into_iter()
        .filter(|b| {
            matches!(
                b.info.split_whitespace().next(),
                Some("sh" | "bash" | "console")
            )
        })
        .map(|b| (b.line, b.body))
        .chain(
            doc.spans()
                .into_iter()
                .filter(|s| s.code.contains("goalkeeper"))
                .map(|s| (s.line, s.code)),
        );
    let mut out = Vec::new();
    for (line, text) in quoted {
        for words in commands(&text) {
            let Some(sets) = command_overrides(&words) else {
                continue;
            };
            if sets.iter().any(|s| s.contains("...") || s.contains('<')) {
                continue;
            }
            if let Err(e) = load_config(None, &sets) {
                out.push(Finding::at(
                    doc,
                    line,
                    format!("`{}` is refused: {e}", words.join(" ")),
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree() -> toml::Table {
        default_tree().expect("the defaults serialize")
    }

    #[test]
    fn a_stale_key_a_wrong_default_and_a_refused_override_are_found() {
        let doc = Doc::from_text(
            "x.md",
            "Set `robot.start_pose` or `watchdog_ms.nothing`.\n\
             The watchdog `watchdog_ms` (150) stops it; `frame_timeout_ms` (100) waits.\n\
             Try `sim.camera.rate_hz = fast`; `sim.camera.rate_hz = 4` is refused.\n\
             Held for `tracker.kalman.max_ball_speed_mps`, default 12 m/s.\n",
        );
        let t = tree();
        let found: Vec<String> = check_spans(&doc, &t)
            .iter()
            .map(ToString::to_string)
            .collect();
        // The keeper-relative key resolves under `keeper` and states the right
        // default; so does `frame_timeout_ms`.
        assert_eq!(found.len(), 4, "{found:#?}");
        assert!(found[0].contains("x.md:1: `robot.start_pose` is no configuration key"));
        assert!(found[1].contains("x.md:1: `watchdog_ms.nothing` is no configuration key"));
        assert!(found[2].contains("x.md:2: `watchdog_ms`: the doc says the default is 150"));
        assert!(
            found[3].contains("x.md:3: `sim.camera.rate_hz = fast` is refused"),
            "{}",
            found[3]
        );
    }

    #[test]
    fn a_stated_default_is_compared_with_the_programs() {
        let doc = Doc::from_text(
            "x.md",
            "`scout.reply_timeout_ms` (default 300 ms) and `scout.reconnect_interval_ms` (500 ms).\n",
        );
        let found = check_spans(&doc, &tree());
        assert_eq!(found.len(), 1, "{found:#?}");
        assert!(
            found[0].message.contains("the doc says the default is 300"),
            "{}",
            found[0]
        );
    }

    #[test]
    fn goalkeeper_commands_are_split_and_their_overrides_loaded() {
        let cmds = commands(
            "cargo run --release -p goalkeeper -- --shots 20 --record game.gkrec && cargo run -p viewer -- game.gkrec\n\
             SOCROB_TEAM_KEY=k cargo run -p goalkeeper -- --set sim.camera.rate_hz=4 \\\n  --real-time  # a comment\n",
        );
        assert_eq!(cmds.len(), 3, "{cmds:?}");
        assert_eq!(
            command_overrides(&cmds[0]),
            Some(vec![
                "shots.limit=20".into(),
                "record=\"game.gkrec\"".into()
            ])
        );
        assert_eq!(command_overrides(&cmds[1]), None);
        assert_eq!(
            command_overrides(&cmds[2]),
            Some(vec![
                "sim.camera.rate_hz=4".into(),
                "sim.pace=\"real_time\"".into()
            ])
        );
        let doc = Doc::from_text(
            "x.md",
            "```sh\ncargo run -p goalkeeper -- --set sim.camera.rate_hz=4\n```\n",
        );
        assert_eq!(check_commands(&doc).len(), 1);
    }
}
