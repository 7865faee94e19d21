//! The repository's own docs pass the checks that need no run: TOML examples
//! load, named keys exist with their stated defaults, quoted `--set`s are
//! accepted, and every command of docs/checks.toml is still quoted with each
//! figure's pattern matching once. (`doccheck --run`, in `.ci/run`, also
//! re-runs those commands.)

use std::path::Path;

use doccheck::{commands, examples, keys, markdown};

#[test]
fn the_docs_agree_with_the_code() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let docs_dir = root.join("docs");
    let mut docs = markdown::read_dir(&docs_dir).expect("docs/ reads");
    docs.push(markdown::Doc::read(&root.join("README.md")).expect("README.md reads"));
    assert!(docs.len() >= 8, "docs/ has its docs");
    let tree = keys::default_tree().expect("the defaults serialize");
    let mut found = Vec::new();
    for doc in &docs {
        found.extend(examples::check(doc));
        found.extend(keys::check_spans(doc, &tree));
        found.extend(keys::check_commands(doc));
    }
    let manifest =
        commands::read_manifest(&docs_dir.join("checks.toml")).expect("the manifest reads");
    assert!(!manifest.checks.is_empty());
    for c in &manifest.checks {
        let doc = markdown::Doc::read(&docs_dir.join(&c.doc)).expect("the check's doc reads");
        found.extend(commands::check_quotes(c, &doc));
    }
    let text: Vec<String> = found.iter().map(ToString::to_string).collect();
    assert!(text.is_empty(), "the docs drifted:\n{}", text.join("\n"));
}
