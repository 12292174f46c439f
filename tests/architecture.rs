//! The shape of the code: no module imports one that imports it back.
//!
//! Each crate's modules are read from their files (`foo.rs` or `foo/mod.rs`) and every path
//! a file names (`crate::a::b`, `super::c`, `self::d`, a child module `e::`) is resolved to
//! the file of the deepest module it names. A `pub use` only re-exports: it is followed to
//! the module it re-exports from and is not an import of its own; `mod x;` declares and is
//! not an import either. Unit test modules (`#[cfg(test)] mod tests { … }` at the end of a
//! file, and the files only tests declare) may reach anywhere. A cycle among what is left
//! is a failure, named file by file.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The crates' source roots, relative to the repository.
const CRATES: [&str; 8] =
    ["model/src", "planner/src", "sim/src", "validate/src", "pipeline/src", "record/src", "src", "python/src"];

/// A module path within a crate: `["mapf", "check"]`.
type ModPath = Vec<String>;

struct Crate {
    root: PathBuf,
    /// File of every module, by module path.
    files: BTreeMap<ModPath, PathBuf>,
    /// Per module, the names it re-exports: name → the path it names.
    reexports: BTreeMap<ModPath, BTreeMap<String, Vec<String>>>,
    /// Per module, its text with comments, tests and `use` re-exports removed.
    code: BTreeMap<ModPath, String>,
    /// Per module, the child modules it declares.
    children: BTreeMap<ModPath, Vec<String>>,
}

fn module_path(root: &Path, file: &Path) -> ModPath {
    let rel = file.strip_prefix(root).expect("under the root").with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|p| p == "mod") || parts == ["lib"] || parts == ["main"] {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The text without line comments and without the unit test module at its end.
fn without_tests_and_comments(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests {") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// The text with `super::` inside an inline module (`mod name { … }`) written `self::`:
/// there it names the file's own module.
fn inline_supers(code: &str) -> String {
    let mut out = code.to_string();
    let mut at = 0;
    while let Some(i) = out[at..].find("mod ") {
        let start = at + i;
        at = start + 4;
        let rest = &out[at..];
        let name_len = rest.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(rest.len());
        if name_len == 0 || !rest[name_len..].trim_start().starts_with('{') {
            continue;
        }
        let open = at + name_len + rest[name_len..].find('{').unwrap_or(0);
        let mut depth = 0;
        let mut close = out.len();
        for (j, ch) in out[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        close = open + j;
                        break;
                    }
                }
                _ => {}
            }
        }
        let inner = out[open..close].replace("super::", "self::");
        out.replace_range(open..close, &inner);
        at = open + inner.len();
    }
    out
}

/// The paths of a `use` tree: `a::{b, c::{d, e}}` gives `a::b`, `a::c::d`, `a::c::e`.
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let plain = tree.split(" as ").next().unwrap_or(tree).trim();
        return vec![plain.to_string()];
    };
    let prefix = tree[..open].trim_end_matches("::");
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let (mut parts, mut depth, mut cur) = (Vec::new(), 0, String::new());
    for ch in inner.chars() {
        match ch {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    parts.push(cur);
    let mut out = Vec::new();
    for p in parts.iter().filter(|p| !p.trim().is_empty()) {
        for e in expand(p) {
            out.push(if e == "self" { prefix.to_string() } else { format!("{prefix}::{e}") });
        }
    }
    out
}

/// Every `pub use` / `pub(crate) use` item of `code`: (its text, where it starts and ends).
fn reexport_items(code: &str) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(i) = code[at..].find("use ") {
        let start = at + i;
        let line_start = code[..start].rfind('\n').map_or(0, |n| n + 1);
        let before = code[line_start..start].trim();
        let end = code[start..].find(';').map_or(code.len(), |e| start + e);
        if before.starts_with("pub") {
            out.push((code[start + 4..end].to_string(), line_start, end + 1));
        }
        at = end.min(code.len() - 1) + 1;
        if at >= code.len() {
            break;
        }
    }
    out
}

impl Crate {
    fn read(root: &Path) -> Crate {
        let mut files = Vec::new();
        rust_files(root, &mut files);
        let mut c = Crate {
            root: root.to_path_buf(),
            files: BTreeMap::new(),
            reexports: BTreeMap::new(),
            code: BTreeMap::new(),
            children: BTreeMap::new(),
        };
        for f in files {
            let m = module_path(root, &f);
            let text = std::fs::read_to_string(&f).expect("a source file reads");
            let mut code = inline_supers(&without_tests_and_comments(&text));
            let mut reexports = BTreeMap::new();
            for (item, start, end) in reexport_items(&code).into_iter().rev() {
                for path in expand(&item.replace('\n', " ")) {
                    let segs: Vec<String> = path.split("::").map(|s| s.trim().to_string()).collect();
                    let name = item_alias(&item, &path).unwrap_or_else(|| segs.last().cloned().unwrap_or_default());
                    reexports.insert(name, segs);
                }
                code.replace_range(start..end, "");
            }
            let children = code
                .lines()
                .filter_map(|l| {
                    let l = l.trim();
                    let rest = l.strip_prefix("pub ").or(l.strip_prefix("pub(crate) ")).unwrap_or(l);
                    rest.strip_prefix("mod ").and_then(|r| r.strip_suffix(';')).map(|n| n.trim().to_string())
                })
                .collect();
            c.files.insert(m.clone(), f);
            c.reexports.insert(m.clone(), reexports);
            c.children.insert(m.clone(), children);
            c.code.insert(m, code);
        }
        c
    }

    /// The module path `segs` names from module `from`, resolved to the file of the deepest
    /// module, following re-exports to where an item comes from.
    fn resolve(&self, from: &ModPath, segs: &[String]) -> Option<ModPath> {
        let (mut base, mut rest) = anchored(from, segs);
        for _ in 0..8 {
            // The deepest module the path names.
            let mut k = rest.len();
            while k > 0 && !self.files.contains_key(&[&base[..], &rest[..k]].concat()) {
                k -= 1;
            }
            let module = [&base[..], &rest[..k]].concat();
            // An item it re-exports from another module of the crate: follow it.
            let Some(name) = rest.get(k) else { return Some(module) };
            let Some(target) = self.reexports.get(&module).and_then(|r| r.get(name)) else { return Some(module) };
            if target.first().is_some_and(|s| s.starts_with("coati") || s == "std") {
                return Some(module);
            }
            let (b, mut r) = anchored(&module, target);
            r.extend(rest[k + 1..].iter().cloned());
            (base, rest) = (b, r);
        }
        None
    }

    /// The modules module `m` imports from, besides itself.
    fn imports(&self, m: &ModPath) -> BTreeSet<ModPath> {
        let code = &self.code[m];
        let mut paths = Vec::new();
        for key in ["crate::", "super::", "self::"] {
            let mut at = 0;
            while let Some(i) = code[at..].find(key) {
                let start = at + i;
                let boundary =
                    code[..start].chars().last().is_none_or(|c| !(c.is_alphanumeric() || c == '_' || c == ':'));
                at = start + key.len();
                if boundary {
                    paths.extend(expand(&path_at(&code[start..])));
                }
            }
        }
        for child in &self.children[m] {
            let key = format!("{child}::");
            let mut at = 0;
            while let Some(i) = code[at..].find(&key) {
                let start = at + i;
                let boundary =
                    code[..start].chars().last().is_none_or(|c| !(c.is_alphanumeric() || c == '_' || c == ':'));
                at = start + key.len();
                if boundary {
                    paths.push(format!("self::{child}"));
                }
            }
        }
        let mut out = BTreeSet::new();
        for p in paths {
            let segs: Vec<String> = p.split("::").map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
            if let Some(target) = self.resolve(m, &segs)
                && &target != m
            {
                out.insert(target);
            }
        }
        out
    }

    /// Every cycle of imports, each as the files in it.
    fn cycles(&self) -> Vec<Vec<PathBuf>> {
        let graph: BTreeMap<ModPath, BTreeSet<ModPath>> =
            self.files.keys().map(|m| (m.clone(), self.imports(m))).collect();
        strongly_connected(&graph)
            .into_iter()
            .filter(|c| c.len() > 1)
            .map(|c| {
                c.iter()
                    .map(|m| self.files[m].strip_prefix(&self.root).unwrap_or(&self.files[m]).to_path_buf())
                    .collect()
            })
            .collect()
    }
}

/// Where a path starts (`crate`, `super`, `self`, or the module itself) and the segments
/// after that.
fn anchored(from: &ModPath, segs: &[String]) -> (ModPath, Vec<String>) {
    match segs.first().map(String::as_str) {
        Some("crate") => (Vec::new(), segs[1..].to_vec()),
        Some("self") => (from.clone(), segs[1..].to_vec()),
        Some("super") => {
            let mut base = from.clone();
            let mut rest = segs;
            while rest.first().is_some_and(|s| s == "super") {
                base.pop();
                rest = &rest[1..];
            }
            (base, rest.to_vec())
        }
        _ => (from.clone(), segs.to_vec()),
    }
}

/// The alias of `path` in a `use` item, when it is imported `as` another name.
fn item_alias(item: &str, path: &str) -> Option<String> {
    let last = path.rsplit("::").next()?;
    let pattern = format!("{last} as ");
    let i = item.find(&pattern)?;
    let rest = &item[i + pattern.len()..];
    Some(rest.split(|c: char| !(c.is_alphanumeric() || c == '_')).next()?.to_string())
}

/// The path that starts `text`: segments joined by `::`, a brace group included.
fn path_at(text: &str) -> String {
    let mut out = String::new();
    let mut depth = 0;
    for ch in text.chars() {
        match ch {
            '{' => depth += 1,
            '}' if depth > 0 => depth -= 1,
            c if depth == 0 && !(c.is_alphanumeric() || c == '_' || c == ':') => break,
            _ => {}
        }
        out.push(ch);
        if depth == 0 && ch == '}' {
            break;
        }
    }
    out.trim_end_matches(':').to_string()
}

/// Tarjan's strongly connected components.
fn strongly_connected(graph: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Vec<Vec<ModPath>> {
    struct State<'a> {
        graph: &'a BTreeMap<ModPath, BTreeSet<ModPath>>,
        index: BTreeMap<&'a ModPath, usize>,
        low: BTreeMap<&'a ModPath, usize>,
        stack: Vec<&'a ModPath>,
        on: BTreeSet<&'a ModPath>,
        out: Vec<Vec<ModPath>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a ModPath) {
        let i = s.index.len();
        s.index.insert(v, i);
        s.low.insert(v, i);
        s.stack.push(v);
        s.on.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            let Some((w, _)) = s.graph.get_key_value(w) else { continue };
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if s.on.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                comp.push(w.clone());
                if w == v {
                    break;
                }
            }
            s.out.push(comp);
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let repo = crate::common::root();
    let mut found = Vec::new();
    for dir in CRATES {
        let c = Crate::read(&repo.join(dir));
        assert!(c.files.len() > 3, "{dir}: {} files read", c.files.len());
        for cycle in c.cycles() {
            let names: Vec<String> = cycle.iter().map(|p| format!("{dir}/{}", p.display())).collect();
            found.push(names.join(" <-> "));
        }
    }
    assert!(
        found.is_empty(),
        "modules that import each other (move what both need into a leaf module):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_check_finds_a_cycle_and_follows_reexports() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    let write = |name: &str, text: &str| std::fs::write(src.join(name), text).unwrap();
    write("lib.rs", "mod a;\nmod b;\nmod leaf;\npub use leaf::Shared;\n");
    write("a.rs", "use crate::b::helper;\npub fn f() { helper() }\n");
    write("b.rs", "use super::a;\nuse crate::Shared;\npub fn helper() {}\nfn g() { a::f() }\n");
    write("leaf.rs", "pub struct Shared;\npub mod inner {\n    use super::Shared;\n}\n");
    let c = Crate::read(src);
    let cycles = c.cycles();
    assert_eq!(cycles, vec![vec![PathBuf::from("b.rs"), PathBuf::from("a.rs")]]);
    // `crate::Shared` is followed through the root's re-export to the leaf; an inline
    // module's `super` is its own file.
    assert!(c.imports(&vec!["leaf".to_string()]).is_empty());
    assert_eq!(c.imports(&vec!["b".to_string()]), BTreeSet::from([vec!["a".to_string()], vec!["leaf".to_string()]]));
    // With the helper in the leaf, the cycle is gone.
    write("a.rs", "use crate::leaf::helper;\npub fn f() { helper() }\n");
    write("leaf.rs", "pub struct Shared;\npub fn helper() {}\n");
    write("b.rs", "use super::a;\nfn g() { a::f() }\n");
    assert!(Crate::read(src).cycles().is_empty());
}
