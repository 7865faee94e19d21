//! The layering of the root `Cargo.toml` is a rule, not a comment: its
//! internal crates are listed bottom-up, and each may depend only on crates
//! listed before it. Apps (workspace members not in the list) are on top: they
//! may depend on any listed crate, never on another app, and no crate depends
//! on an app.
//!
//! Dev-dependencies follow the same rule. A test of crate X that needs a crate
//! above X tests their composition, so it belongs to the crate above (as the
//! runtime's tests run the keeper's core on the simulated robot); an upward
//! dev-dependency would also make X's tests build everything above it. Read
//! from `cargo metadata --no-deps`, so features and targets count alike.

mod common;

use common::workspace_root;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// The internal crates in the order the root manifest lists them, with their
/// paths relative to the workspace root.
fn internal_list(root: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let start = text
        .find("# Internal crates")
        .expect("the root Cargo.toml marks its internal list with `# Internal crates`");
    text[start..]
        .lines()
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| !l.trim_start().starts_with('#'))
        .map(|l| {
            let (name, rest) = l.split_once('=').expect("`name = { path = \"…\" }`");
            let path = rest
                .split('"')
                .nth(1)
                .expect("an internal crate is named by its path");
            (name.trim().to_owned(), path.to_owned())
        })
        .collect()
}

/// Workspace members: name → (manifest directory relative to the root, its
/// dependencies on members: name and kind).
type Members = BTreeMap<String, (String, Vec<(String, String)>)>;

fn members(root: &Path) -> Members {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(root)
        .output()
        .unwrap();
    testsupport::assert_success(&out);
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let root_str = root.to_str().unwrap();
    let packages = meta["packages"].as_array().unwrap();
    let names: Vec<&str> = packages.iter().filter_map(|p| p["name"].as_str()).collect();
    packages
        .iter()
        .map(|p| {
            let dir = Path::new(p["manifest_path"].as_str().unwrap())
                .parent()
                .unwrap()
                .to_str()
                .unwrap()
                .strip_prefix(root_str)
                .unwrap()
                .trim_start_matches('/')
                .to_owned();
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                // A member by path: a registry crate of the same name is not one.
                .filter(|d| {
                    d["path"].is_string() && names.contains(&d["name"].as_str().unwrap_or(""))
                })
                .map(|d| {
                    let kind = d["kind"].as_str().unwrap_or("normal").to_owned();
                    (d["name"].as_str().unwrap().to_owned(), kind)
                })
                .collect();
            (p["name"].as_str().unwrap().to_owned(), (dir, deps))
        })
        .collect()
}

/// Every dependency that breaks the rule, as a sentence.
fn violations(list: &[(String, String)], members: &Members) -> Vec<String> {
    let rank = |name: &str| list.iter().position(|(n, _)| n == name);
    let mut found = Vec::new();
    for (name, (_, deps)) in members {
        for (dep, kind) in deps {
            match (rank(name), rank(dep)) {
                (Some(a), Some(b)) if b >= a => found.push(format!(
                    "{name} ({}.) depends ({kind}) on {dep} ({}.), which is not listed before it",
                    a + 1,
                    b + 1
                )),
                (_, None) => found.push(format!(
                    "{name} depends ({kind}) on the app {dep}: nothing depends on an app"
                )),
                _ => {}
            }
        }
    }
    found
}

#[test]
fn every_crate_depends_only_on_crates_listed_before_it_and_apps_are_on_top() {
    let root = workspace_root();
    let list = internal_list(&root);
    let members = members(&root);
    // The list and the workspace agree: every listed crate is a member at its
    // path, every member outside apps/ is listed.
    for (name, path) in &list {
        let (dir, _) = members
            .get(name)
            .unwrap_or_else(|| panic!("{name} is listed but no workspace member"));
        assert_eq!(dir, path, "{name}'s path");
    }
    for (name, (dir, _)) in &members {
        let listed = list.iter().any(|(n, _)| n == name);
        assert!(
            listed || dir.starts_with("apps/"),
            "{name} ({dir}) is neither in the internal list nor an app"
        );
    }
    let found = violations(&list, &members);
    assert!(found.is_empty(), "layering broken:\n{}", found.join("\n"));
    // The check itself: an upward edge and a dependency on an app are seen.
    let mut broken = members.clone();
    let (first, _) = &list[0];
    let (last, _) = list.last().unwrap();
    broken
        .get_mut(first)
        .unwrap()
        .1
        .push((last.clone(), "dev".into()));
    broken
        .get_mut(last)
        .unwrap()
        .1
        .push(("goalkeeper".into(), "normal".into()));
    assert_eq!(violations(&list, &broken).len(), 2);
}
