//! Names quoted in the docs exist in the code. A doc that names `Lwr::fit` after the method
//! moved, or a type after it was renamed, sends its reader looking for nothing; the compiler
//! never reads Markdown, so this check does.
//!
//! What counts as a quoted Rust name, in an inline code span of a Markdown file (fenced
//! blocks are examples, compiled elsewhere or shell):
//! - a path, `Type::member` or `module::item` (with `()`, arguments, generics or `!` after
//!   it), whose first segment is not a foreign crate;
//! - a bare name called without arguments, `fit_raw()`;
//! - a bare type-like word of two or more humps, `GwdlFit`.
//!
//! A path's last two segments are checked: when the owner is a type, enum or trait of ours,
//! the member must be one of its methods, associated items, fields or variants (or of a
//! trait it implements); otherwise the member must be defined somewhere. Python and C names
//! count for calls and bare words, since the docs quote the bindings too. Names that only a
//! macro's table spells (generated setters, for instance) count as defined.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// Names of other projects the docs quote beside ours: Rust's and Python's standard
/// libraries, scikit-learn, pyo3, faer, mcap and the LWPR C++ library.
const FOREIGN_NAMES: [&str; 17] = [
    "TryFrom",
    "GlobalAlloc",
    "clippy",
    "forbid",
    "help",
    "Python",
    "MatRef",
    "MessageStream",
    "MessageReader",
    "LinearReader",
    "ValueError",
    "TypeError",
    "OSError",
    "OverflowError",
    "RegressorMixin",
    "BaseEstimator",
    "LWPR_Object",
];

/// What the repository's sources define.
#[derive(Default)]
pub struct Defined {
    /// Every named item, variant and field, and every name a `use` brings in.
    items: BTreeSet<String>,
    /// Types, enums and traits of ours, with their members.
    members: BTreeMap<String, BTreeSet<String>>,
    /// The traits each type implements.
    traits_of: BTreeMap<String, BTreeSet<String>>,
    /// Modules and crates of ours (an owner whose members are checked loosely).
    modules: BTreeSet<String>,
    /// Identifiers inside macro invocations: the tables declarative macros expand.
    macro_words: BTreeSet<String>,
    /// Names defined by the Python package and the C headers.
    foreign: BTreeSet<String>,
    /// Crates that are not ours (from `Cargo.lock`), and the standard library's.
    foreign_crates: BTreeSet<String>,
}

struct Collector<'a> {
    defined: &'a mut Defined,
}

impl Collector<'_> {
    fn member(&mut self, owner: &str, name: String) {
        self.defined.items.insert(name.clone());
        self.defined.members.entry(owner.to_string()).or_default().insert(name);
    }
}

fn words_of(tokens: proc_macro2::TokenStream, out: &mut BTreeSet<String>) {
    for tree in tokens {
        match tree {
            proc_macro2::TokenTree::Ident(i) => {
                out.insert(i.to_string());
            }
            proc_macro2::TokenTree::Group(g) => words_of(g.stream(), out),
            _ => {}
        }
    }
}

fn last_ident(path: &syn::Path) -> Option<String> {
    path.segments.last().map(|s| s.ident.to_string())
}

fn use_names(tree: &syn::UseTree, out: &mut Vec<String>) {
    match tree {
        syn::UseTree::Path(p) => use_names(&p.tree, out),
        syn::UseTree::Name(n) => out.push(n.ident.to_string()),
        syn::UseTree::Rename(r) => out.push(r.rename.to_string()),
        syn::UseTree::Group(g) => g.items.iter().for_each(|t| use_names(t, out)),
        syn::UseTree::Glob(_) => {}
    }
}

impl<'ast> Visit<'ast> for Collector<'_> {
    fn visit_item_fn(&mut self, i: &'ast syn::ItemFn) {
        self.defined.items.insert(i.sig.ident.to_string());
        syn::visit::visit_item_fn(self, i);
    }
    fn visit_item_struct(&mut self, i: &'ast syn::ItemStruct) {
        let name = i.ident.to_string();
        self.defined.items.insert(name.clone());
        self.defined.members.entry(name.clone()).or_default();
        for field in &i.fields {
            if let Some(f) = &field.ident {
                self.member(&name, f.to_string());
            }
        }
        syn::visit::visit_item_struct(self, i);
    }
    fn visit_item_enum(&mut self, i: &'ast syn::ItemEnum) {
        let name = i.ident.to_string();
        self.defined.items.insert(name.clone());
        self.defined.members.entry(name.clone()).or_default();
        for v in &i.variants {
            self.member(&name, v.ident.to_string());
        }
        syn::visit::visit_item_enum(self, i);
    }
    fn visit_item_trait(&mut self, i: &'ast syn::ItemTrait) {
        let name = i.ident.to_string();
        self.defined.items.insert(name.clone());
        self.defined.members.entry(name.clone()).or_default();
        for item in &i.items {
            let member = match item {
                syn::TraitItem::Fn(f) => f.sig.ident.to_string(),
                syn::TraitItem::Const(c) => c.ident.to_string(),
                syn::TraitItem::Type(t) => t.ident.to_string(),
                _ => continue,
            };
            self.member(&name, member);
        }
        syn::visit::visit_item_trait(self, i);
    }
    fn visit_item_impl(&mut self, i: &'ast syn::ItemImpl) {
        let owner = match &*i.self_ty {
            syn::Type::Path(ty) => last_ident(&ty.path),
            _ => None,
        };
        if let Some(owner) = owner {
            if let Some(trait_name) = i.trait_.as_ref().and_then(|(_, p, _)| last_ident(p)) {
                self.defined.traits_of.entry(owner.clone()).or_default().insert(trait_name);
            }
            for item in &i.items {
                let member = match item {
                    syn::ImplItem::Fn(f) => f.sig.ident.to_string(),
                    syn::ImplItem::Const(c) => c.ident.to_string(),
                    syn::ImplItem::Type(t) => t.ident.to_string(),
                    _ => continue,
                };
                self.member(&owner, member);
            }
        }
        syn::visit::visit_item_impl(self, i);
    }
    fn visit_item_mod(&mut self, i: &'ast syn::ItemMod) {
        self.defined.items.insert(i.ident.to_string());
        self.defined.modules.insert(i.ident.to_string());
        syn::visit::visit_item_mod(self, i);
    }
    fn visit_item_const(&mut self, i: &'ast syn::ItemConst) {
        self.defined.items.insert(i.ident.to_string());
        syn::visit::visit_item_const(self, i);
    }
    fn visit_item_static(&mut self, i: &'ast syn::ItemStatic) {
        self.defined.items.insert(i.ident.to_string());
        syn::visit::visit_item_static(self, i);
    }
    fn visit_item_type(&mut self, i: &'ast syn::ItemType) {
        self.defined.items.insert(i.ident.to_string());
        syn::visit::visit_item_type(self, i);
    }
    fn visit_item_use(&mut self, i: &'ast syn::ItemUse) {
        let mut names = Vec::new();
        use_names(&i.tree, &mut names);
        self.defined.items.extend(names);
    }
    fn visit_item_macro(&mut self, i: &'ast syn::ItemMacro) {
        if let Some(name) = &i.ident {
            self.defined.items.insert(name.to_string());
        }
        syn::visit::visit_item_macro(self, i);
    }
    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        words_of(m.tokens.clone(), &mut self.defined.macro_words);
    }
}

/// The module a source file is: its stem, its folder's name for `mod.rs`, or `None` for a
/// crate root (named after its package instead).
fn module_of(file: &Path) -> Option<String> {
    let stem = file.file_stem()?.to_str()?;
    match stem {
        "lib" | "main" => None,
        "mod" => Some(file.parent()?.file_name()?.to_str()?.to_string()),
        _ => Some(stem.to_string()),
    }
}

/// Names `def`ined or `class`ed in Python, or declared in a C header.
fn foreign_names(text: &str, out: &mut BTreeSet<String>) {
    let ident = |s: &str| -> String {
        s.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect()
    };
    for line in text.lines() {
        let t = line.trim_start();
        for keyword in ["def ", "class ", "typedef struct ", "struct "] {
            if let Some(rest) = t.strip_prefix(keyword) {
                out.insert(ident(rest));
            }
        }
        // C prototypes: `type name(`.
        if let Some(name) = t.find('(').and_then(|open| t[..open].split_whitespace().last()) {
            out.insert(ident(name.trim_start_matches('*')));
        }
    }
}

impl Defined {
    /// Parses every Rust source and reads every Python file and C header among `files`.
    pub fn collect(root: &Path, files: &[PathBuf]) -> Defined {
        let mut defined = Defined::default();
        for file in files {
            let ext = file.extension().and_then(|e| e.to_str()).unwrap_or("");
            let Ok(text) = fs::read_to_string(root.join(file)) else { continue };
            match ext {
                "rs" => {
                    let parsed = syn::parse_file(&text)
                        .unwrap_or_else(|e| panic!("{}: does not parse: {e}", file.display()));
                    if let Some(module) = module_of(file) {
                        defined.modules.insert(module.clone());
                        defined.items.insert(module);
                    }
                    Collector { defined: &mut defined }.visit_file(&parsed);
                }
                "py" | "pyi" | "h" | "hpp" => foreign_names(&text, &mut defined.foreign),
                "toml" if file.ends_with("Cargo.toml") => {
                    for line in text.lines() {
                        if let Some(name) = line.strip_prefix("name = \"") {
                            let name = name.trim_end_matches('"').replace('-', "_");
                            defined.modules.insert(name.clone());
                            defined.items.insert(name);
                        }
                    }
                }
                _ => {}
            }
        }
        // Our packages' short names inside the workspace (`generalize::Policy`).
        let manifest = fs::read_to_string(root.join("Cargo.toml")).unwrap();
        for line in manifest.lines() {
            if let Some((short, rest)) = line.split_once(" = { package = ")
                && rest.contains("path = ")
            {
                defined.modules.insert(short.replace('-', "_"));
            }
        }
        let lock = fs::read_to_string(root.join("Cargo.lock")).unwrap();
        defined.foreign_crates = lock
            .lines()
            .filter_map(|l| l.strip_prefix("name = \""))
            .map(|n| n.trim_end_matches('"').replace('-', "_"))
            .filter(|n| !defined.modules.contains(n))
            .chain(
                ["std", "core", "alloc", "numpy", "np", "sklearn", "ray", "pytest"]
                    .map(String::from),
            )
            .collect();
        defined.foreign.extend(FOREIGN_NAMES.map(String::from));
        defined
    }

    fn is_defined(&self, name: &str) -> bool {
        self.items.contains(name) || self.macro_words.contains(name)
    }

    fn is_member(&self, owner: &str, member: &str) -> bool {
        let own = |o: &str| self.members.get(o).is_some_and(|m| m.contains(member));
        own(owner)
            || self.traits_of.get(owner).is_some_and(|ts| ts.iter().any(|t| own(t)))
            || (self.macro_words.contains(owner) && self.macro_words.contains(member))
    }

    /// Why the quoted `span` names nothing, or `None` when it names something (or is not a
    /// Rust name at all).
    pub fn problem(&self, span: &str) -> Option<String> {
        let name = span.trim().trim_start_matches('&');
        let name = name.split(['(', '<', '!', ' ', '{', '[']).next().unwrap_or("");
        let is_ident = |s: &str| {
            s.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        };
        let segments: Vec<&str> = name.split("::").collect();
        if segments.iter().any(|s| !is_ident(s)) {
            return None;
        }
        // Only the head of the span up to its first bracket or space was taken: a span that
        // goes on with anything but a call's or a macro's or a type's arguments is prose.
        let rest = &span.trim().trim_start_matches('&')[name.len()..];
        if !(rest.is_empty() || rest.starts_with(['(', '<', '!'])) {
            return None;
        }
        if segments.len() >= 2 {
            let first = segments[0];
            if self.foreign_crates.contains(first) && !self.items.contains(first) {
                return None;
            }
            let (owner, member) = (segments[segments.len() - 2], segments[segments.len() - 1]);
            let foreign = |s: &str| self.foreign.contains(s) && !self.members.contains_key(s);
            if foreign(owner) || foreign(member) {
                return None;
            }
            let ours =
                |s: &str| matches!(s, "crate" | "self" | "super") || self.modules.contains(s);
            if self.members.contains_key(owner) {
                if !self.is_member(owner, member) {
                    return Some(format!("`{span}`: `{owner}` has no `{member}`"));
                }
            } else if ours(owner) || self.is_defined(owner) {
                if !self.is_defined(member) {
                    return Some(format!("`{span}`: nothing named `{member}` is defined"));
                }
            } else {
                return Some(format!("`{span}`: nothing named `{owner}` is defined"));
            }
            return None;
        }
        let word = segments[0];
        // A call with arguments is as often formula as code (`sign(v)`, `n_x(i)`): only an
        // empty call, `fit_raw()`, is taken for a function's name.
        let called = rest == "()";
        let type_like = word.chars().next().is_some_and(|c| c.is_ascii_uppercase())
            && word.chars().skip(1).any(|c| c.is_ascii_uppercase())
            && word.chars().any(|c| c.is_ascii_lowercase())
            && !word.contains('_');
        if (called || type_like) && !self.is_defined(word) && !self.foreign.contains(word) {
            let what = if called { "function" } else { "type" };
            return Some(format!("`{span}`: no {what} named `{word}` is defined"));
        }
        None
    }
}

/// The inline code spans of a Markdown text outside fenced blocks, with their line numbers.
pub fn code_spans(text: &str) -> Vec<(usize, String)> {
    let mut fenced = false;
    let mut spans = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let parts: Vec<&str> = line.split('`').collect();
        // Odd pieces are inside backticks; an unclosed last one is not a span.
        for k in (1..parts.len().saturating_sub(1)).step_by(2) {
            spans.push((i + 1, parts[k].to_string()));
        }
    }
    spans
}
