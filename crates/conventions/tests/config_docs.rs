//! Every configuration field says its default in its doc comment, and says
//! the real one.
//!
//! A configuration struct (or enum) derives `Deserialize` with
//! `#[serde(deny_unknown_fields)]`: the workspace's typed settings, read from
//! TOML. Each field's doc comment holds one of
//! - `Default: VALUE`: a number (as rounded in the text: `2.094` or `2π/3` for
//!   120°), `true`/`false`, a word or a quoted string (an enum's or a string's
//!   serde form), `[…]`, or `none` (`absent`) for an absent option; free text
//!   may follow;
//! - `Required`: the key has no serde default (its table's default, if the
//!   table has one, may be stated instead);
//! - for a table whose default is not its type's own: `Default: its type's,
//!   except `key = VALUE`, …` (every key it changes), or for a type without a
//!   default of its own used by several fields (the four hues) every key.
//!
//! The sources are parsed with `syn`. The values are the real ones: every
//! configuration type with a `Default` is a [`roots`] entry, its default
//! serialized to JSON, and the fields are walked along it; what serde fills in
//! for a missing key (`None`, a bare `#[serde(default)]`'s zero) counts too.
//! The test fails for a field without a statement, a stated value that is not
//! the default, `Required` on a key with a default (or the reverse), and a
//! configuration type with a `Default` that is no root. Apps' settings can
//! only be stated: no crate depends on an app.

mod common;

use common::workspace_root;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

/// The defaults the fields are checked against: every configuration type's
/// `Default`, serialized; for one without, what serde gives around its
/// required keys.
fn roots() -> Vec<Root> {
    vec![
        root::<behaviour::GoalkeeperConfig>(),
        root::<behaviour::Improvements>(),
        root::<behaviour::config::BodyConfig>(),
        root::<behaviour::predicates::PredicateConfig>(),
        root::<behaviour::config::tasks::TaskConfig>(),
        root::<behaviour::tracker::KalmanConfig>(),
        root::<behaviour::tracker::ReportTrackerConfig>(),
        root::<behaviour::tracker::TrackerConfig>(),
        root::<control::ArcLawConfig>(),
        root::<control::DangerZone>(),
        root::<control::FinalApproachConfig>(),
        root::<control::InterceptionConfig>(),
        root::<control::LineLawConfig>(),
        root::<control::PostureLawConfig>(),
        root::<control::RadiusAdaptation>(),
        root::<defender::DefenderConfig>(),
        root::<evdevmouse::MouseConfig>(),
        root::<experiment::SeriesConfig>(),
        root::<experiment::LyingBallConfig>(),
        root::<field::BlindSector>(),
        root::<field::FieldConfig>(),
        root::<gpiokicker::GpioKickerConfig>(),
        root::<halt::HaltConfig>(),
        root::<kinematics::AccelerationLimits>(),
        root::<kinematics::DiffDriveConfig>(),
        root::<omnirender::Lighting>(),
        root::<omnirender::Miscalibration>(),
        root::<omnirender::Palette>(),
        root::<omnivision::ColourModels>(),
        root::<omnivision::ColourThresholds>(),
        root::<omnivision::EmptySpotConfig>(),
        root::<omnivision::RobotDetectorConfig>(),
        root::<pinhole::PinholeConfig>(),
        root::<pinhole::Mounting>(),
        given::<refbox::RefboxConfig>("address = \"127.0.0.1:28097\""),
        root::<runtime::config::RefereeConfig>(),
        root::<runtime::config::RobotConfig>(),
        root::<runtime::config::ShotsConfig>(),
        root::<runtime::config::TeamConfig>(),
        root::<runtime::kicker::KickerConfig>(),
        root::<runtime::mouse::MouseSettings>(),
        root::<scout::ScoutConfig>(),
        root::<selfloc::LocalizerConfig>(),
        root::<selfloc::PoseTrackerConfig>(),
        root::<sim::CameraConfig>(),
        root::<sim::ContactConfig>(),
        root::<sim::FrontCameraConfig>(),
        root::<sim::GridConfig>(),
        root::<sim::MonteCarloConfig>(),
        root::<sim::KickerBallConfig>(),
        root::<sim::ScoutDynamics>(),
        root::<simrobot::LocalizationStandIn>(),
        root::<simrobot::MouseModel>(),
        root::<simrobot::Occluder>(),
        root::<simrobot::SimRobotConfig>(),
        root::<v4l2camera::CameraSettings>(),
        root::<v4l2camera::servo::ServoConfig>(),
    ]
}

/// Files read with serde that hold no settings: a frame set's manifest rows
/// (columns), and the docs check's list of commands and figures (crate
/// `doccheck`, whole).
const NOT_SETTINGS: &[&str] = &["frameset::ManifestRow", "doccheck"];

struct Root {
    krate: &'static str,
    name: &'static str,
    value: Value,
}

/// A type's crate and name, from its path (`runtime::config::RobotConfig`).
fn named<T>() -> (&'static str, &'static str) {
    let path = std::any::type_name::<T>();
    let krate = path.split("::").next().unwrap_or(path);
    let name = path.rsplit("::").next().unwrap_or(path);
    (krate, name)
}

fn root<T: Default + Serialize>() -> Root {
    let (krate, name) = named::<T>();
    Root {
        krate,
        name,
        value: serde_json::to_value(T::default()).unwrap(),
    }
}

/// A configuration without a `Default`: what serde gives around the required
/// keys in `toml_text` (whose values are the test's).
fn given<T: serde::de::DeserializeOwned + Serialize>(toml_text: &str) -> Root {
    let (krate, name) = named::<T>();
    let t: T = toml::from_str(toml_text).unwrap();
    Root {
        krate,
        name,
        value: serde_json::to_value(t).unwrap(),
    }
}

/// One field of a configuration struct (or of a variant of a configuration enum).
#[derive(Clone)]
struct Field {
    rust: String,
    key: String,
    doc: String,
    ty: syn::Type,
    flatten: bool,
    /// No serde default: neither the field's nor its container's, nor an
    /// `Option`'s `None`.
    required: bool,
    /// What serde fills in when the key is absent and no parent default says:
    /// `None` for an `Option`, the zero of a plain type under a bare
    /// `#[serde(default)]`; unknown (`None`) otherwise.
    implied: Option<Value>,
}

/// A configuration struct or enum, as the source declares it.
#[derive(Clone)]
struct Decl {
    krate: String,
    file: PathBuf,
    name: String,
    /// Struct fields, or per variant (serde name) its fields.
    fields: Vec<Field>,
    variants: Vec<(String, Vec<Field>)>,
    /// Internally tagged enum: the tag's key.
    tag: Option<String>,
    has_default: bool,
}

/// Everything the sources hold: configuration declarations, and per file the
/// crate each imported name comes from.
struct Sources {
    decls: Vec<Decl>,
    /// file → (imported name → crate or `crate`).
    imports: BTreeMap<PathBuf, BTreeMap<String, String>>,
    /// (crate, type) → the type it (de)serializes as (`#[serde(try_from/into)]`).
    proxies: BTreeMap<(String, String), String>,
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `#[serde(...)]` arguments of `attrs`, as `(name, string value if any)`.
fn serde_args(attrs: &[syn::Attribute]) -> Vec<(String, Option<String>)> {
    let mut out = Vec::new();
    for a in attrs.iter().filter(|a| a.path().is_ident("serde")) {
        let _ = a.parse_nested_meta(|m| {
            let name = m
                .path
                .get_ident()
                .map(ToString::to_string)
                .unwrap_or_default();
            let value = match m.value() {
                Ok(v) => v.parse::<syn::LitStr>().ok().map(|s| s.value()),
                Err(_) => None,
            };
            out.push((name, value));
            Ok(())
        });
    }
    out
}

fn doc(attrs: &[syn::Attribute]) -> String {
    attrs
        .iter()
        .filter(|a| a.path().is_ident("doc"))
        .filter_map(|a| match &a.meta {
            syn::Meta::NameValue(nv) => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value()),
                _ => None,
            },
            _ => None,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn derives(attrs: &[syn::Attribute], what: &str) -> bool {
    attrs
        .iter()
        .filter(|a| a.path().is_ident("derive"))
        .any(|a| {
            let mut found = false;
            let _ = a.parse_nested_meta(|m| {
                found |= m.path.segments.last().is_some_and(|s| s.ident == what);
                Ok(())
            });
            found
        })
}

/// A name in serde's `rename_all` convention.
fn renamed(name: &str, rule: Option<&str>) -> String {
    let snake = || {
        let mut s = String::new();
        for (i, c) in name.chars().enumerate() {
            if c.is_uppercase() && i > 0 {
                s.push('_');
            }
            s.extend(c.to_lowercase());
        }
        s
    };
    match rule {
        Some("snake_case") => snake(),
        Some("lowercase") => name.to_lowercase(),
        Some("kebab-case") => snake().replace('_', "-"),
        _ => name.to_owned(),
    }
}

fn fields(named: &syn::FieldsNamed, rule: Option<&str>, container_default: bool) -> Vec<Field> {
    named
        .named
        .iter()
        .filter_map(|f| {
            let rust = f.ident.as_ref()?.to_string();
            let args = serde_args(&f.attrs);
            if args.iter().any(|(n, _)| n == "skip") {
                return None;
            }
            let key = args
                .iter()
                .find(|(n, _)| n == "rename")
                .and_then(|(_, v)| v.clone())
                .unwrap_or_else(|| renamed(&rust, rule));
            Some(Field {
                key,
                doc: doc(&f.attrs),
                ty: f.ty.clone(),
                flatten: args.iter().any(|(n, _)| n == "flatten"),
                required: !container_default
                    && !args.iter().any(|(n, _)| n == "default")
                    && !is_option(&f.ty),
                implied: implied(&f.ty, &args),
                rust,
            })
        })
        .collect()
}

fn imports(tree: &syn::UseTree, first: Option<&str>, out: &mut BTreeMap<String, String>) {
    match tree {
        syn::UseTree::Path(p) => {
            let seg = p.ident.to_string();
            imports(&p.tree, Some(first.unwrap_or(&seg)), out);
        }
        syn::UseTree::Name(n) => {
            if let Some(f) = first {
                out.insert(n.ident.to_string(), f.to_owned());
            }
        }
        syn::UseTree::Rename(r) => {
            if let Some(f) = first {
                out.insert(r.rename.to_string(), f.to_owned());
            }
        }
        syn::UseTree::Group(g) => {
            for t in &g.items {
                imports(t, first, out);
            }
        }
        syn::UseTree::Glob(_) => {}
    }
}

fn scan() -> Sources {
    let root = workspace_root();
    let mut files = Vec::new();
    for top in ["crates", "apps"] {
        let Ok(entries) = std::fs::read_dir(root.join(top)) else {
            continue;
        };
        for e in entries.flatten() {
            rust_files(&e.path().join("src"), &mut files);
        }
    }
    files.sort();
    let mut s = Sources {
        decls: Vec::new(),
        imports: BTreeMap::new(),
        proxies: BTreeMap::new(),
    };
    let mut defaults = Vec::new();
    for file in files {
        let rel = file.strip_prefix(&root).unwrap().to_path_buf();
        let krate = crate_name(&root, &rel);
        let text = std::fs::read_to_string(&file).unwrap();
        let ast = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", rel.display()));
        let mut names = BTreeMap::new();
        collect(&ast.items, &krate, &rel, &mut s, &mut names, &mut defaults);
        s.imports.insert(rel, names);
    }
    for d in &mut s.decls {
        d.has_default |= defaults.contains(&(d.krate.clone(), d.name.clone()));
    }
    s
}

/// A file's crate: the package name of the directory under crates/ or apps/.
fn crate_name(root: &Path, rel: &Path) -> String {
    let dir: PathBuf = rel.components().take(2).collect();
    let manifest = std::fs::read_to_string(root.join(dir).join("Cargo.toml")).unwrap();
    let t: toml::Table = toml::from_str(&manifest).unwrap();
    t["package"]["name"].as_str().unwrap().replace('-', "_")
}

fn collect(
    items: &[syn::Item],
    krate: &str,
    rel: &Path,
    s: &mut Sources,
    names: &mut BTreeMap<String, String>,
    defaults: &mut Vec<(String, String)>,
) {
    for item in items {
        match item {
            syn::Item::Use(u) => imports(&u.tree, None, names),
            syn::Item::Mod(m) => {
                if let Some((_, inner)) = &m.content {
                    collect(inner, krate, rel, s, names, defaults);
                }
            }
            syn::Item::Impl(i) => {
                let is_default = i.trait_.as_ref().is_some_and(|(_, p, _)| {
                    p.segments.last().is_some_and(|x| x.ident == "Default")
                });
                if let (true, syn::Type::Path(p)) = (is_default, &*i.self_ty)
                    && let Some(last) = p.path.segments.last()
                {
                    defaults.push((krate.to_owned(), last.ident.to_string()));
                }
            }
            syn::Item::Struct(st) => struct_decl(st, krate, rel, s),
            syn::Item::Enum(en) => enum_decl(en, krate, rel, s),
            _ => {}
        }
    }
}

fn struct_decl(st: &syn::ItemStruct, krate: &str, rel: &Path, s: &mut Sources) {
    let args = serde_args(&st.attrs);
    let name = st.ident.to_string();
    if let Some((_, Some(proxy))) = args.iter().find(|(n, _)| n == "try_from" || n == "from") {
        s.proxies
            .insert((krate.to_owned(), name.clone()), proxy.clone());
    }
    let config = derives(&st.attrs, "Deserialize")
        && args.iter().any(|(n, _)| n == "deny_unknown_fields")
        && !NOT_SETTINGS.contains(&format!("{krate}::{name}").as_str())
        && !NOT_SETTINGS.contains(&krate);
    let syn::Fields::Named(named) = &st.fields else {
        return;
    };
    if !config {
        return;
    }
    let rule = args
        .iter()
        .find(|(n, _)| n == "rename_all")
        .and_then(|(_, v)| v.as_deref());
    s.decls.push(Decl {
        krate: krate.to_owned(),
        file: rel.to_path_buf(),
        fields: fields(named, rule, args.iter().any(|(n, _)| n == "default")),
        variants: Vec::new(),
        tag: None,
        has_default: derives(&st.attrs, "Default"),
        name,
    });
}

fn enum_decl(en: &syn::ItemEnum, krate: &str, rel: &Path, s: &mut Sources) {
    let args = serde_args(&en.attrs);
    if !(derives(&en.attrs, "Deserialize") && args.iter().any(|(n, _)| n == "deny_unknown_fields"))
        || NOT_SETTINGS.contains(&krate)
    {
        return;
    }
    let rule = args
        .iter()
        .find(|(n, _)| n == "rename_all")
        .and_then(|(_, v)| v.as_deref());
    let variants = en
        .variants
        .iter()
        .filter_map(|v| match &v.fields {
            syn::Fields::Named(named) => Some((
                renamed(&v.ident.to_string(), rule),
                fields(named, None, false),
            )),
            _ => None,
        })
        .collect();
    s.decls.push(Decl {
        krate: krate.to_owned(),
        file: rel.to_path_buf(),
        name: en.ident.to_string(),
        fields: Vec::new(),
        variants,
        tag: args
            .iter()
            .find(|(n, _)| n == "tag")
            .and_then(|(_, v)| v.clone()),
        has_default: derives(&en.attrs, "Default"),
    });
}

/// See [`Field::implied`].
fn implied(ty: &syn::Type, args: &[(String, Option<String>)]) -> Option<Value> {
    let default = args.iter().find(|(n, _)| n == "default");
    if let Some((_, Some(_))) = default {
        return None; // `default = "function"`
    }
    if is_option(ty) {
        return Some(Value::Null);
    }
    default?;
    let syn::Type::Path(p) = ty else { return None };
    match p.path.segments.last()?.ident.to_string().as_str() {
        "f32" | "f64" => Some(serde_json::json!(0.0)),
        "u8" | "u16" | "u32" | "u64" | "usize" | "i32" | "i64" => Some(serde_json::json!(0)),
        "bool" => Some(Value::Bool(false)),
        "String" => Some(Value::String(String::new())),
        "Vec" => Some(Value::Array(Vec::new())),
        _ => None,
    }
}

fn is_option(ty: &syn::Type) -> bool {
    matches!(ty, syn::Type::Path(p) if p.path.segments.last().is_some_and(|s| s.ident == "Option"))
}

/// The named type inside `Option<…>`, `Box<…>` or `Vec<…>`, with its path's
/// first segment when written with one (`refbox::RefboxConfig`).
fn inner(ty: &syn::Type) -> Option<(Option<String>, String)> {
    let syn::Type::Path(p) = ty else { return None };
    let last = p.path.segments.last()?;
    let name = last.ident.to_string();
    if matches!(name.as_str(), "Option" | "Box" | "Vec")
        && let syn::PathArguments::AngleBracketed(a) = &last.arguments
        && let Some(syn::GenericArgument::Type(t)) = a.args.first()
    {
        return inner(t);
    }
    let first = (p.path.segments.len() > 1).then(|| p.path.segments[0].ident.to_string());
    Some((first, name))
}

impl Sources {
    /// The configuration declaration `ty` names from `parent`'s file.
    fn resolve(&self, parent: &Decl, ty: &syn::Type) -> Option<&Decl> {
        let (first, name) = inner(ty)?;
        let from = first
            .or_else(|| self.imports.get(&parent.file)?.get(&name).cloned())
            .unwrap_or_else(|| "crate".into());
        let krate = match from.as_str() {
            "crate" | "self" | "super" => parent.krate.clone(),
            other => other.to_owned(),
        };
        let name = self
            .proxies
            .get(&(krate.clone(), name.clone()))
            .cloned()
            .unwrap_or(name);
        self.find(&krate, &name).or_else(|| {
            // Re-exported from another crate: the only declaration of that name.
            let mut all = self.decls.iter().filter(|d| d.name == name);
            let one = all.next()?;
            all.next().is_none().then_some(one)
        })
    }

    /// How many configuration fields are of type `decl`.
    fn uses(&self, decl: &Decl) -> usize {
        self.decls
            .iter()
            .flat_map(|d| {
                let variants = d.variants.iter().flat_map(|(_, f)| f);
                d.fields.iter().chain(variants).map(move |f| (d, f))
            })
            .filter(|(d, f)| {
                self.resolve(d, &f.ty)
                    .is_some_and(|n| n.krate == decl.krate && n.name == decl.name)
            })
            .count()
    }

    fn find(&self, krate: &str, name: &str) -> Option<&Decl> {
        self.decls
            .iter()
            .find(|d| d.krate == krate && d.name == name)
    }
}

/// The stated default: the text after `Default:`, or `Required`.
enum Stated {
    Value(String),
    Required,
}

fn stated(doc: &str) -> Option<Stated> {
    if let Some(at) = doc.find("Default:") {
        let rest = doc[at + "Default:".len()..].trim_start();
        return Some(Stated::Value(token(rest)));
    }
    doc.split(|c: char| !c.is_alphanumeric())
        .any(|w| w == "Required")
        .then_some(Stated::Required)
}

/// The value at the start of `text`: a bracketed list, a quoted string, or a
/// word (a trailing `.`, `,` or `;` is punctuation, not the value's).
fn token(text: &str) -> String {
    let close = match text.chars().next() {
        Some('[') => Some(']'),
        Some('"') => Some('"'),
        Some('`') => Some('`'),
        _ => None,
    };
    if let Some(c) = close
        && let Some(end) = text[1..].find(c)
    {
        return text[..end + 2].to_owned();
    }
    let word: String = text.chars().take_while(|c| !c.is_whitespace()).collect();
    word.trim_end_matches(['.', ',', ';', ')']).to_owned()
}

/// Whether the stated `text` is `value`.
fn matches(text: &str, value: &Value) -> bool {
    let text = text.trim_matches('`');
    match value {
        Value::Null => text.eq_ignore_ascii_case("none") || text == "absent",
        Value::Bool(b) => text == b.to_string(),
        Value::Number(n) => n.as_f64().is_some_and(|v| number_matches(text, v)),
        Value::String(s) => text.trim_matches('"') == s,
        Value::Array(_) => toml::from_str::<toml::Table>(&format!("v = {text}"))
            .ok()
            .and_then(|t| serde_json::to_value(&t["v"]).ok())
            .is_some_and(|v| same(&v, value)),
        Value::Object(_) => false,
    }
}

/// The number as written, rounded as written: `2.094` is 2.0944 ± 0.0005.
fn number_matches(text: &str, v: f64) -> bool {
    let clean = text.replace('_', "");
    if let Some((k, n)) = clean.split_once('π') {
        // `π/2`, `2π/3`, `π`
        let k = if k.is_empty() {
            Ok(1.0)
        } else {
            k.parse::<f64>()
        };
        let n = match n.strip_prefix('/') {
            Some(d) => d.parse::<f64>(),
            None if n.is_empty() => Ok(1.0),
            None => return false,
        };
        return matches!((k, n), (Ok(k), Ok(n)) if (k * std::f64::consts::PI / n - v).abs() < 1e-12);
    }
    let Ok(stated) = clean.parse::<f64>() else {
        return false;
    };
    let (mantissa, exp) = match clean.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (clean.as_str(), 0),
    };
    let decimals = mantissa
        .split_once('.')
        .map_or(0, |(_, d)| i32::try_from(d.len()).unwrap_or(0));
    let tolerance = 0.5 * 10f64.powi(exp - decimals);
    stated == v || (stated - v).abs() <= tolerance.min(0.5)
}

/// JSON equality with numbers compared as f64.
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q))
        }
        _ => a == b,
    }
}

/// What the check found, by field (`crate::Struct::field`): a field reached
/// along several paths is judged on each, reported once.
#[derive(Default)]
struct Report {
    problems: BTreeMap<String, String>,
    checked: BTreeSet<String>,
    stated_only: BTreeSet<String>,
    /// Declarations walked, and whether a default came along.
    walked: BTreeSet<(String, String, bool)>,
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

/// The root holding `decl`'s own default.
fn rooted<'a>(roots: &'a [Root], decl: &Decl) -> Option<&'a Root> {
    roots
        .iter()
        .find(|r| r.krate == decl.krate && r.name == decl.name)
}

/// The keys (dotted, below `prefix`) where `value` differs from `own`.
fn differences(prefix: &str, value: &Value, own: &Value, out: &mut Vec<(String, Value)>) {
    let (Value::Object(v), Value::Object(o)) = (value, own) else {
        return;
    };
    for (k, vv) in v {
        let key = join(prefix, k);
        match o.get(k) {
            Some(ov) if vv.is_object() && ov.is_object() => differences(&key, vv, ov, out),
            Some(ov) if same(vv, ov) => {}
            _ if vv.is_object() => differences(&key, vv, &Value::Object(Default::default()), out),
            _ => out.push((key, vv.clone())),
        }
    }
}

/// Where a field is declared and reached.
struct At<'a> {
    /// `crate::Struct::field`.
    id: String,
    /// The declaring file and the key path, for the message.
    shown: String,
    doc: &'a str,
}

impl Report {
    /// Checks `decl`'s fields against `value` (its default as its parent or
    /// root holds it; `None` when no default reaches it: statements are then
    /// only required).
    fn walk(
        &mut self,
        src: &Sources,
        roots: &[Root],
        decl: &Decl,
        value: Option<&Value>,
        path: &str,
    ) {
        let first = self
            .walked
            .insert((decl.krate.clone(), decl.name.clone(), value.is_some()));
        if !first && value.is_none() {
            return;
        }
        if let Some(tag) = &decl.tag {
            let chosen = value
                .and_then(|v| v.get(tag))
                .and_then(Value::as_str)
                .map(str::to_owned);
            for (variant, fields) in &decl.variants {
                let v = value.filter(|_| chosen.as_deref() == Some(variant.as_str()));
                let path = format!("{path}[{tag} = {variant}]");
                self.fields(src, roots, decl, fields, v, &path);
            }
            return;
        }
        self.fields(src, roots, decl, &decl.fields, value, path);
    }

    fn fields(
        &mut self,
        src: &Sources,
        roots: &[Root],
        decl: &Decl,
        fields: &[Field],
        value: Option<&Value>,
        path: &str,
    ) {
        for f in fields {
            let key = join(path, &f.key);
            let here = if f.flatten {
                value
            } else {
                value.and_then(|v| v.get(&f.key))
            };
            let here = here.or(f.implied.as_ref().filter(|_| value.is_none()));
            let at = At {
                id: format!("{}::{}::{}", decl.krate, decl.name, f.rust),
                shown: format!("{}: {key}", decl.file.display()),
                doc: &f.doc,
            };
            let Some(nested) = src.resolve(decl, &f.ty) else {
                self.leaf(&at, here, f.required);
                continue;
            };
            match (rooted(roots, nested), here) {
                // A table with its own default: its fields state that one,
                // this field what its parent's default changes in it.
                (Some(own), Some(v)) if v.is_object() => self.changes(&at, v, &own.value),
                // Its type's default, stated there.
                (Some(_), None) if !f.required => {}
                (Some(_), other) => self.leaf(&at, other, f.required),
                // A table whose type has no default, used by this field only:
                // its fields state what this default holds.
                (None, Some(v)) if v.is_object() && src.uses(nested) == 1 => {
                    let below = if f.flatten { path } else { &key };
                    self.walk(src, roots, nested, Some(v), below);
                }
                // Used by several (`yellow` and `blue` hues): its fields say
                // whether its keys are required, this field what it holds.
                (None, Some(v)) if v.is_object() => {
                    self.changes(&at, v, &Value::Object(serde_json::Map::new()));
                    self.walk(src, roots, nested, None, &key);
                }
                (None, other @ (None | Some(Value::Null))) => {
                    self.leaf(&at, other, f.required);
                    self.walk(src, roots, nested, None, &key);
                }
                (None, other) => self.leaf(&at, other, f.required),
            }
        }
    }

    fn problem(&mut self, at: &At, message: String) {
        self.problems
            .entry(at.id.clone())
            .or_insert_with(|| format!("{} ({}): {message}", at.id, at.shown));
    }

    /// A table field whose default differs from its type's own (`own`; empty
    /// for a type without one): each changed key is written `` `key = VALUE` ``
    /// in its doc.
    fn changes(&mut self, at: &At, value: &Value, own: &Value) {
        let mut diffs = Vec::new();
        differences("", value, own, &mut diffs);
        let mut unstated = Vec::new();
        for (k, v) in diffs {
            let needle = format!("`{k} = ");
            let Some(i) = at.doc.find(&needle) else {
                unstated.push(format!("`{k} = {}`", suggestion(&v)));
                continue;
            };
            let text = at.doc[i + needle.len()..].split('`').next().unwrap_or("");
            if !matches(text, &v) {
                let message = format!("states `{k} = {text}`, the default is {}", suggestion(&v));
                self.problem(at, message);
                return;
            }
        }
        if unstated.is_empty() {
            self.checked.insert(at.id.clone());
            return;
        }
        let except = if own.as_object().is_some_and(|o| !o.is_empty()) {
            "its type's, except "
        } else {
            ""
        };
        let message = format!(
            "the doc states no default (write `Default: {except}{}`)",
            unstated.join(", ")
        );
        self.problem(at, message);
    }

    fn leaf(&mut self, at: &At, value: Option<&Value>, required: bool) {
        match (stated(at.doc), value) {
            (None, v) => {
                let write = match v {
                    Some(v) => format!("Default: {}", suggestion(v)),
                    None if required => "Required".to_owned(),
                    None => "Default: …".to_owned(),
                };
                self.problem(at, format!("the doc states no default (write `{write}`)"));
            }
            (Some(Stated::Required), _) if required => {
                self.checked.insert(at.id.clone());
            }
            (Some(Stated::Required), v) => {
                let d = v.map_or_else(|| "a serde default".into(), suggestion);
                self.problem(at, format!("says Required but the key has {d}"));
            }
            // A key its table requires, in a table with a default: either.
            (Some(Stated::Value(_)), None) if required => {
                self.problem(at, "states a default, but the key is required".into());
            }
            (Some(Stated::Value(t)), Some(v)) if !v.is_object() => {
                if matches(&t, v) {
                    self.checked.insert(at.id.clone());
                } else {
                    let message =
                        format!("states `Default: {t}`, the default is {}", suggestion(v));
                    self.problem(at, message);
                }
            }
            (Some(_), _) => {
                self.stated_only.insert(at.id.clone());
            }
        }
    }
}

/// How a default is best written in a doc (numbers to 4 decimals at most).
fn suggestion(v: &Value) -> String {
    match v {
        Value::Null => "none".into(),
        Value::String(s) => format!("\"{s}\""),
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            let short = format!("{x:?}");
            if short.len() <= 8 {
                short
            } else {
                let r = format!("{x:.4}");
                r.trim_end_matches('0').to_owned()
            }
        }
        other => other.to_string(),
    }
}

#[test]
fn every_configuration_field_states_its_real_default() {
    let src = scan();
    let roots = roots();
    let mut report = Report::default();
    for r in &roots {
        let decl = src.find(r.krate, r.name).unwrap_or_else(|| {
            panic!("root {}::{} is not a configuration struct", r.krate, r.name)
        });
        report.walk(&src, &roots, decl, Some(&r.value), r.name);
    }
    for d in &src.decls {
        // An app's settings: no test crate may depend on an app, so only stated.
        if d.has_default && rooted(&roots, d).is_none() && !d.file.starts_with("apps") {
            let at = At {
                id: format!("{}::{}", d.krate, d.name),
                shown: d.file.display().to_string(),
                doc: "",
            };
            report.problem(
                &at,
                "has a Default that is no root: add it to roots()".into(),
            );
        } else if !report
            .walked
            .iter()
            .any(|(k, n, _)| *k == d.krate && *n == d.name)
        {
            report.walk(&src, &roots, d, None, &d.name);
        }
    }
    let mut fields: BTreeSet<&String> = report.checked.iter().collect();
    fields.extend(&report.stated_only);
    fields.extend(report.problems.keys());
    eprintln!(
        "{} configuration declarations, {} fields: {} checked against the default, {} stated without a value to compare, {} problems",
        src.decls.len(),
        fields.len(),
        report.checked.len(),
        report.stated_only.len(),
        report.problems.len()
    );
    assert!(
        report.problems.is_empty(),
        "{} configuration fields:\n{}",
        report.problems.len(),
        report
            .problems
            .values()
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn the_statement_reader_reads_what_the_docs_write() {
    let v = |s: &str| match stated(s) {
        Some(Stated::Value(t)) => t,
        Some(Stated::Required) => "REQUIRED".into(),
        None => "NONE".into(),
    };
    assert_eq!(v("Speed gain, 1/s. Default: 1.5."), "1.5");
    assert_eq!(v("Full view, rad. Default: 2.094 (120°)."), "2.094");
    assert_eq!(v("Name. Default: \"socrob\" (the team)."), "\"socrob\"");
    assert_eq!(v("Endpoints. Default: [] (none)."), "[]");
    assert_eq!(v("Where it listens. Required."), "REQUIRED");
    assert_eq!(v("A required thing, lower case."), "NONE");
    assert!(matches("2.094", &serde_json::json!(120_f64.to_radians())));
    assert!(matches(
        "π/2",
        &serde_json::json!(std::f64::consts::FRAC_PI_2)
    ));
    assert!(matches("2π/3", &serde_json::json!(120_f64.to_radians())));
    assert!(!matches(
        "π/3",
        &serde_json::json!(std::f64::consts::FRAC_PI_2)
    ));
    assert!(!matches("2.09", &serde_json::json!(2.1)));
    assert!(matches("200", &serde_json::json!(200)));
    assert!(!matches("200", &serde_json::json!(201)));
    assert!(matches("1e-3", &serde_json::json!(0.001)));
    assert!(matches("odometry", &serde_json::json!("odometry")));
    assert!(matches("none", &Value::Null));
    assert!(matches("absent", &Value::Null));
    assert!(!matches("absent", &serde_json::json!(0)));
    assert!(matches("[1, 2.5]", &serde_json::json!([1, 2.5])));
    assert!(!matches("true", &serde_json::json!(false)));
}
