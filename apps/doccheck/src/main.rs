//! `doccheck`: the docs against the code. Without `--run` it loads the TOML
//! examples, checks the keys and the quoted `--set`s, and that every command of
//! `docs/checks.toml` is still quoted; with `--run` it also re-runs those
//! commands and compares their figures. Exit code 1 when anything drifted.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Parser;
use doccheck::{Finding, commands, examples, keys, markdown};

/// Checks docs/ and the README against the program.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    /// The repository's root.
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Also re-run the commands of docs/checks.toml and compare their figures.
    #[arg(long)]
    run: bool,
    /// With `--run`: the commands' `--release` builds in the dev profile, as the
    /// test suite built them (CI: no second build of the tree; the same figures).
    #[arg(long, requires = "run")]
    dev: bool,
}

fn main() {
    match check(&Cli::parse()) {
        Ok(0) => println!("doccheck: the docs agree with the code"),
        Ok(n) => {
            println!("doccheck: {n} findings");
            std::process::exit(1);
        }
        Err(e) => {
            eprintln!("doccheck: {e:#}");
            std::process::exit(2);
        }
    }
}

fn check(cli: &Cli) -> Result<usize> {
    let docs_dir = cli.root.join("docs");
    let mut docs = markdown::read_dir(&docs_dir).context("reading docs/")?;
    docs.push(markdown::Doc::read(&cli.root.join("README.md")).context("reading README.md")?);
    let tree = keys::default_tree().map_err(anyhow::Error::msg)?;
    let mut found: Vec<Finding> = Vec::new();
    for doc in &docs {
        found.extend(examples::check(doc));
        found.extend(keys::check_spans(doc, &tree));
        found.extend(keys::check_commands(doc));
    }
    let mut manifest =
        commands::read_manifest(&docs_dir.join("checks.toml")).map_err(anyhow::Error::msg)?;
    if cli.dev {
        for c in &mut manifest.checks {
            c.run = Some(commands::in_dev_profile(
                c.run.as_deref().unwrap_or(&c.command),
            ));
        }
    }
    // With --run: the commands' builds first, then each `cargo run` as its binary.
    let target_dir = if cli.run {
        let dir = commands::target_dir(&cli.root).map_err(anyhow::Error::msg)?;
        for b in commands::builds(&manifest.checks) {
            eprintln!("building: {b}");
            if let Err(e) = commands::run(&commands::build_check(&b), &cli.root) {
                anyhow::bail!("{e}");
            }
        }
        Some(dir)
    } else {
        None
    };
    let total = manifest.checks.len();
    for (i, c) in manifest.checks.iter().enumerate() {
        let doc = markdown::Doc::read(&docs_dir.join(&c.doc))
            .with_context(|| format!("reading {}", c.doc.display()))?;
        found.extend(commands::check_quotes(c, &doc));
        if let Some(dir) = &target_dir {
            let started = Instant::now();
            eprint!("[{}/{total}] {} … ", i + 1, c.command);
            let direct = commands::Check {
                run: Some(commands::direct(
                    c.run.as_deref().unwrap_or(&c.command),
                    dir,
                )),
                ..c.clone()
            };
            match commands::run(&direct, &cli.root) {
                Ok(out) => found.extend(commands::compare(c, &doc, &out)),
                Err(e) => found.push(Finding::at(&doc, 0, e)),
            }
            eprintln!("{:.1} s", started.elapsed().as_secs_f64());
        }
    }
    for f in &found {
        println!("{f}");
    }
    Ok(found.len())
}
