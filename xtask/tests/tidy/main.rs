//! Repository hygiene that no compiler checks: file paths quoted in docs and comments
//! exist, packages named in `cargo -p` commands exist, every declared dependency is used,
//! constants quoted in docs match the code, and the README's library example is the
//! downstream example's `main.rs`; and Rust names quoted in the docs exist (`names.rs`).
//!
//! Each check collects every problem and fails once with all of them, each naming the file
//! and line, so one run shows everything to fix.

mod names;

use std::collections::BTreeSet;
use std::fs;
use std::path::{Component, Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask sits in the workspace root").into()
}

/// Folders that hold generated or foreign files, never sources.
const SKIP_DIRS: [&str; 4] = ["target", ".git", "results", "node_modules"];

/// Every file of the repository (relative paths), outside [`SKIP_DIRS`].
fn repo_files(root: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
        entries.sort();
        for path in entries {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            if path.is_dir() {
                if !SKIP_DIRS.contains(&name.as_str()) {
                    walk(root, &path, out);
                }
            } else {
                out.push(path.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    let mut out = Vec::new();
    walk(root, root, &mut out);
    out
}

/// The prose of a file that may quote paths: all of a Markdown file; the comment lines of
/// Rust, TOML and shell files. Each line comes with its 1-based number.
fn prose_lines(path: &Path, text: &str) -> Vec<(usize, String)> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let is_script = path.starts_with(".ci");
    text.lines()
        .enumerate()
        .filter_map(|(i, line)| {
            let t = line.trim_start();
            let keep = match ext {
                "md" => true,
                "rs" => t.starts_with("//"),
                "toml" => t.starts_with('#'),
                _ => is_script && t.starts_with('#'),
            };
            keep.then(|| (i + 1, line.to_string()))
        })
        .collect()
}

/// Lexically normalized `base/rel` (`.` and `..` resolved), or `None` above the root.
fn join_normalized(base: &Path, rel: &str) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in base.join(rel).components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            c => out.push(c),
        }
    }
    Some(out)
}

/// `a{b,c}d` → `abd`, `acd` (one level of braces, as the docs write file sets).
fn expand_braces(word: &str) -> Vec<String> {
    match (word.find('{'), word.find('}')) {
        (Some(open), Some(close)) if open < close => word[open + 1..close]
            .split(',')
            .flat_map(|alt| expand_braces(&format!("{}{alt}{}", &word[..open], &word[close + 1..])))
            .collect(),
        _ => vec![word.to_string()],
    }
}

/// GitHub's anchor of a Markdown heading.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .chars()
        .filter_map(|c| match c {
            ' ' | '-' => Some('-'),
            '_' => Some('_'),
            c if c.is_alphanumeric() => Some(c.to_ascii_lowercase()),
            _ => None,
        })
        .collect()
}

fn anchors(markdown: &str) -> BTreeSet<String> {
    let mut in_code = false;
    let mut out = BTreeSet::new();
    for line in markdown.lines() {
        if line.starts_with("```") {
            in_code = !in_code;
        } else if !in_code && line.starts_with('#') {
            out.insert(slug(line.trim_start_matches('#')));
        }
    }
    out
}

/// Extensions of the files a doc or comment refers to.
const REFERENCED: [&str; 7] = ["md", "rs", "csv", "toml", "svg", "json", "sh"];

/// Words that look like file names and are not: host names.
const NOT_PATHS: [&str; 2] = ["docs.rs", "crates.io"];

/// The words of a line that look like a repository path: they contain a `/` and end in
/// one of [`REFERENCED`], or start with a top-level folder of the repository; or they are
/// a bare `*.md` or `*.rs` name. URLs, absolute paths and placeholders are not paths.
fn path_words(line: &str, top_dirs: &BTreeSet<String>) -> Vec<String> {
    let separators = |c: char| c.is_whitespace() || "`()[]\"'<>|;=".contains(c);
    line.split(separators)
        .map(|w| w.trim_end_matches(['.', ',', ':', '!', '?']).trim_start_matches("./"))
        .filter(|w| !w.is_empty())
        .filter(|w| !w.contains("://") && !w.starts_with('/') && !w.starts_with('~'))
        .filter(|w| !NOT_PATHS.contains(w))
        .filter(|w| !w.contains(['*', '$', '%', '\\', '&']) && !w.contains("..."))
        .filter(|w| {
            let file = w.split('#').next().unwrap();
            let ext = Path::new(file).extension().and_then(|e| e.to_str()).unwrap_or("");
            let first = file.split('/').next().unwrap();
            let first = first.trim_start_matches("../");
            if file.contains('/') {
                REFERENCED.contains(&ext) || top_dirs.contains(first)
            } else {
                // Bare names: `lib.rs`, `README.md`. A bare `x.csv` in a command line is
                // an output the reader picks, not a reference.
                matches!(ext, "md" | "rs")
                    && file.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            }
        })
        .map(str::to_string)
        .collect()
}

/// Why `word`, quoted in `file`, does not resolve, or `None` when it does.
fn resolve(root: &Path, files: &BTreeSet<PathBuf>, file: &Path, word: &str) -> Option<String> {
    let (path, anchor) = match word.split_once('#') {
        Some((p, a)) => (p, Some(a)),
        None => (word, None),
    };
    let path = path.trim_end_matches('/');
    // Generated, not committed: `cargo xtask reproduce-table1` writes results/, cargo target/.
    if path.starts_with("results") || path.starts_with("target") {
        return None;
    }
    let dir = file.parent().unwrap_or(Path::new(""));
    let package =
        file.ancestors().find(|a| files.contains(&a.join("Cargo.toml"))).unwrap_or(Path::new(""));
    let exists = |p: &Path| files.contains(p) || files.iter().any(|f| f.starts_with(p));
    let found = expand_braces(path).into_iter().all(|alt| {
        let mut candidates: Vec<PathBuf> = [Path::new(""), dir, package]
            .iter()
            .filter_map(|base| join_normalized(base, &alt))
            .collect();
        if !word.contains('/') {
            // A bare file name names a file of that name anywhere in the repository.
            return files.iter().any(|f| f.file_name().is_some_and(|n| n == alt.as_str()));
        }
        // `tests/no_alloc.rs` in a doc outside any package: some package's file.
        if package.as_os_str().is_empty() {
            for f in files.iter().filter(|f| f.ends_with("Cargo.toml")) {
                candidates.push(f.parent().unwrap().join(&alt));
            }
        }
        candidates.iter().any(|c| exists(c))
    });
    if !found {
        return Some(format!("`{word}`: no such file or folder"));
    }
    if let Some(anchor) = anchor.filter(|a| !a.is_empty()) {
        let target = if path.is_empty() {
            Some(file.to_path_buf())
        } else {
            [Path::new(""), dir]
                .iter()
                .filter_map(|b| join_normalized(b, path))
                .find(|c| files.contains(c))
        };
        if let Some(target) = target.filter(|t| t.extension().is_some_and(|e| e == "md")) {
            let text = fs::read_to_string(root.join(&target)).unwrap();
            if !anchors(&text).contains(anchor) {
                return Some(format!("`{word}`: {} has no heading #{anchor}", target.display()));
            }
        }
    }
    None
}

/// Files the repository must not point to: it stands alone.
fn foreign_references() -> [String; 3] {
    // Spelled in pieces so this file does not trip its own check.
    [["PLANT", ".md"].concat(), ["DES", "IGN"].concat(), ["../", "shared"].concat()]
}

fn is_this_file(file: &Path) -> bool {
    file.starts_with("xtask/tests/tidy")
}

/// The text of a file to scan, or `None` for binary files and links (`crates/*/LICENSE-*`,
/// `crates/forcegen/README.md`), whose targets are scanned themselves.
fn scanned_text(root: &Path, file: &Path) -> Option<String> {
    let link = fs::symlink_metadata(root.join(file)).ok()?.file_type().is_symlink();
    if link || is_this_file(file) { None } else { fs::read_to_string(root.join(file)).ok() }
}

/// The problems of every path quoted in docs and comments under `root`.
fn path_problems(root: &Path) -> Vec<String> {
    let list = repo_files(root);
    let files: BTreeSet<PathBuf> = list.iter().cloned().collect();
    let top_dirs: BTreeSet<String> = list
        .iter()
        .filter_map(|f| {
            let mut c = f.components();
            let first = c.next()?;
            c.next().map(|_| first.as_os_str().to_string_lossy().into_owned())
        })
        .chain(["results".to_string(), "target".to_string()])
        .collect();
    let mut problems = Vec::new();
    for file in &list {
        let Some(text) = scanned_text(root, file) else { continue };
        for (n, line) in prose_lines(file, &text) {
            for bad in foreign_references() {
                if line.contains(&bad) {
                    problems.push(format!(
                        "{}:{n}: refers to {bad}, which is not part of the repository",
                        file.display()
                    ));
                }
            }
            for word in path_words(&line, &top_dirs) {
                if let Some(why) = resolve(root, &files, file, &word) {
                    problems.push(format!("{}:{n}: {why}", file.display()));
                }
            }
        }
    }
    problems
}

#[test]
fn quoted_paths_exist() {
    let problems = path_problems(&root());
    assert!(problems.is_empty(), "broken references:\n{}", problems.join("\n"));
}

/// A repository with one broken reference of each kind fails the check, naming each.
#[test]
fn a_broken_reference_is_caught() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    fs::create_dir_all(root.join("docs")).unwrap();
    fs::create_dir_all(root.join("crates/a/src")).unwrap();
    fs::write(root.join("crates/a/Cargo.toml"), "[package]\nname = \"a\"\n").unwrap();
    fs::write(root.join("docs/plant.md"), "# The plant\n\n## The model\n").unwrap();
    let spec = ["PLANT", ".md"].concat();
    fs::write(
        root.join("crates/a/src/lib.rs"),
        format!(
            "//! See docs/plant.md#the-model and `src/lib.rs`.\n\
             //! See docs/plant.md#no-such-heading.\n\
             //! See docs/gone.md and `crates/a/src/missing.rs`.\n\
             //! As {spec} §4 says.\n\
             // A `fixtures/demo{{1,2}}.csv` set.\n"
        ),
    )
    .unwrap();
    let problems = path_problems(root);
    let want = [
        "crates/a/src/lib.rs:2: `docs/plant.md#no-such-heading`: docs/plant.md has no heading #no-such-heading".to_string(),
        "crates/a/src/lib.rs:3: `docs/gone.md`: no such file or folder".to_string(),
        "crates/a/src/lib.rs:3: `crates/a/src/missing.rs`: no such file or folder".to_string(),
        format!("crates/a/src/lib.rs:4: refers to {spec}, which is not part of the repository"),
        format!("crates/a/src/lib.rs:4: `{spec}`: no such file or folder"),
        "crates/a/src/lib.rs:5: `fixtures/demo{1,2}.csv`: no such file or folder".to_string(),
    ];
    assert_eq!(problems, want);
}

/// `[package] name` of every workspace member, with its folder.
fn workspace_packages(root: &Path) -> Vec<(String, PathBuf)> {
    let manifest = fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let members = manifest.split("members = [").nth(1).unwrap().split(']').next().unwrap();
    members
        .split(',')
        .map(|m| m.trim().trim_matches('"'))
        .filter(|m| !m.is_empty())
        .map(|m| {
            let text = fs::read_to_string(root.join(m).join("Cargo.toml")).unwrap();
            let name = text
                .lines()
                .find_map(|l| l.strip_prefix("name = \""))
                .and_then(|l| l.strip_suffix('"'))
                .unwrap_or_else(|| panic!("{m}/Cargo.toml: no package name"));
            (name.to_string(), PathBuf::from(m))
        })
        .collect()
}

#[test]
fn packages_in_cargo_commands_exist() {
    let root = root();
    let names: BTreeSet<String> = workspace_packages(&root).into_iter().map(|(n, _)| n).collect();
    let mut problems = Vec::new();
    for file in repo_files(&root) {
        let Some(text) = scanned_text(&root, &file) else { continue };
        for (n, line) in prose_lines(&file, &text) {
            let words: Vec<&str> = line.split(|c: char| c.is_whitespace() || c == '`').collect();
            if !line.contains("cargo ") {
                continue;
            }
            for pair in words.windows(2) {
                let named = pair[1].chars().next().is_some_and(|c| c.is_ascii_alphabetic());
                if matches!(pair[0], "-p" | "--package") && named && !names.contains(pair[1]) {
                    problems.push(format!(
                        "{}:{n}: `{} {}`: no workspace package of that name",
                        file.display(),
                        pair[0],
                        pair[1]
                    ));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The dependency names declared in `section` (`dependencies`, `dev-dependencies`) of a
/// manifest, as code names them (`-` → `_`).
fn declared(manifest: &str, section: &str) -> Vec<String> {
    let header = format!("[{section}]");
    let mut inside = false;
    let mut out = Vec::new();
    for line in manifest.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            inside = t == header;
        } else if inside && !t.is_empty() && !t.starts_with('#') {
            let key = t.split(['=', '.']).next().unwrap().trim();
            out.push(key.replace('-', "_"));
        }
    }
    out
}

/// Whether Rust source `text` names crate `ident`: `ident::`, `use ident;`,
/// `use ident as`, `extern crate ident`.
fn names_crate(text: &str, ident: &str) -> bool {
    text.match_indices(ident).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            return false;
        }
        let after = &text[i + ident.len()..];
        let head = text[..i].trim_end();
        after.starts_with("::")
            || ((head.ends_with("use") || head.ends_with("extern crate"))
                && (after.starts_with(';') || after.starts_with(" as ")))
    })
}

fn rust_sources(root: &Path, dirs: &[PathBuf]) -> String {
    let mut text = String::new();
    for f in repo_files(root) {
        if f.extension().is_some_and(|e| e == "rs") && dirs.iter().any(|d| f.starts_with(d)) {
            text += &fs::read_to_string(root.join(&f)).unwrap();
        }
    }
    text
}

#[test]
fn every_declared_dependency_is_used() {
    let root = root();
    let mut problems = Vec::new();
    for (name, dir) in workspace_packages(&root) {
        let manifest = fs::read_to_string(root.join(&dir).join("Cargo.toml")).unwrap();
        let lib_code = rust_sources(&root, &[dir.join("src"), dir.join("build.rs")]);
        let all_code = rust_sources(&root, std::slice::from_ref(&dir));
        for (section, code) in [("dependencies", &lib_code), ("dev-dependencies", &all_code)] {
            for dep in declared(&manifest, section) {
                if !names_crate(code, &dep) {
                    problems.push(format!("{name}: [{section}] `{dep}` is never used"));
                }
            }
        }
    }
    assert!(problems.is_empty(), "unused dependencies:\n{}", problems.join("\n"));
}

/// Constants that docs quote: (doc, text with `{}` where the value goes, source file,
/// constant). The doc must contain the text with the constant's value in it.
const QUOTED_CONSTANTS: &[(&str, &str, &str, &str)] = &[
    ("docs/methods.md", "leaves of {})", "crates/generalize/src/nearest.rs", "LEAF"),
    ("docs/methods.md", "`s ≤ {} · |mean|`", "crates/regress/src/standardize.rs", "CONSTANT_REL"),
    (
        "docs/methods.md",
        "runs in parallel above {} rows",
        "crates/regress/src/predict.rs",
        "PARALLEL_BATCH_THRESHOLD",
    ),
    (
        "docs/methods.md",
        "so models take at most {} inputs",
        "crates/regress/src/lwr/mod.rs",
        "LWR_MAX_INPUTS",
    ),
    (
        "docs/methods.md",
        "until no assignment changes (at most {})",
        "crates/regress/src/centres.rs",
        "MAX_LLOYD",
    ),
    (
        "docs/methods.md",
        "reported from `GAP_WARNING_STEPS` = {},",
        "crates/motion/src/resampling.rs",
        "GAP_WARNING_STEPS",
    ),
    (
        "docs/methods.md",
        "an error above `DEFAULT_MAX_GAP_STEPS` = {} (`--max-gap`)",
        "crates/motion/src/resampling.rs",
        "DEFAULT_MAX_GAP_STEPS",
    ),
    (
        "docs/plant.md",
        "execution run r uses {} + r",
        "crates/plant/src/streams.rs",
        "EXECUTION_SEED_BASE",
    ),
];

/// The value of `const NAME: T = VALUE;` in `source`, as written there.
fn constant_value(source: &str, name: &str) -> Option<String> {
    let decl = format!("const {name}:");
    let line = source.lines().find(|l| {
        let t = l.trim_start();
        let t = t.strip_prefix("pub(crate) ").or_else(|| t.strip_prefix("pub ")).unwrap_or(t);
        t.starts_with(&decl)
    })?;
    Some(line.split('=').nth(1)?.trim().trim_end_matches(';').trim().to_string())
}

#[test]
fn constants_quoted_in_docs_match_the_code() {
    let root = root();
    let squash = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut problems = Vec::new();
    for &(doc, quote, source, name) in QUOTED_CONSTANTS {
        let code = fs::read_to_string(root.join(source)).unwrap();
        let Some(value) = constant_value(&code, name) else {
            problems.push(format!("{source}: no constant {name}"));
            continue;
        };
        let want = quote.replace("{}", &value);
        let text = squash(&fs::read_to_string(root.join(doc)).unwrap());
        if !text.contains(&squash(&want)) {
            problems.push(format!("{doc}: should say \"{want}\" ({source}: {name} = {value})"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The README's library example is, byte for byte, the downstream example's `main.rs`,
/// which `tests/downstream.rs` builds and runs outside the workspace.
#[test]
fn readme_example_is_the_downstream_main() {
    let root = root();
    let readme = fs::read_to_string(root.join("README.md")).unwrap();
    let start = readme.find("```rust,no_run\n").expect("README: a ```rust,no_run block") + 15;
    let block = &readme[start..start + readme[start..].find("```").unwrap()];
    let main = fs::read_to_string(root.join("examples/downstream/src/main.rs")).unwrap();
    assert!(
        block == main,
        "README.md's library example and examples/downstream/src/main.rs differ: edit both"
    );
}

/// The problems of every Rust name quoted in the repository's Markdown.
fn name_problems(root: &Path) -> Vec<String> {
    let files = repo_files(root);
    let defined = names::Defined::collect(root, &files);
    let mut problems = Vec::new();
    for file in files.iter().filter(|f| f.extension().is_some_and(|e| e == "md")) {
        let Some(text) = scanned_text(root, file) else { continue };
        for (n, span) in names::code_spans(&text) {
            if let Some(why) = defined.problem(&span) {
                problems.push(format!("{}:{n}: {why}", file.display()));
            }
        }
    }
    problems
}

#[test]
fn names_quoted_in_docs_exist() {
    let problems = name_problems(&root());
    assert!(problems.is_empty(), "names that do not exist:\n{}", problems.join("\n"));
}

#[test]
fn a_misquoted_name_is_caught() {
    let root = root();
    let defined = names::Defined::collect(&root, &repo_files(&root));
    for good in [
        "TaskPolicy::step",
        "TaskPolicy::step(x, v, a)",
        "Row::Oracle",
        "align::dtw()",
        "faer::Mat",
    ] {
        assert_eq!(defined.problem(good), None, "{good}");
    }
    for bad in
        ["TaskPolicy::stepp", "Lwr::fit_raw()", "GwdlFit", "no_such_function()", "Rw::Oracle"]
    {
        assert!(defined.problem(bad).is_some(), "{bad} passed");
    }
}
