//! docs/architecture.md kept true: every top-level module of the library has its row in
//! the module table, and every row names a module that exists. A new module lands with
//! its line there, saying which layer it belongs to.

use std::path::Path;

fn read(rel: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The `pub mod` names of lib.rs.
fn modules() -> Vec<String> {
    read("src/lib.rs")
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|rest| rest.trim_end_matches(';').trim().to_string())
        .collect()
}

/// The names in the first column of the table under "## The library, module by module".
fn documented() -> Vec<String> {
    let doc = read("../../docs/architecture.md");
    let at = doc
        .find("## The library, module by module")
        .expect("the module table's heading");
    let table = &doc[at..];
    let end = table[3..].find("\n## ").map_or(table.len(), |i| i + 3);
    table[..end]
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .map(|name| name.trim_end_matches('/').to_string())
        .collect()
}

#[test]
fn every_module_is_in_the_architecture_table() {
    let (mods, doc) = (modules(), documented());
    assert!(mods.len() >= 20, "lib.rs modules: {mods:?}");
    let missing: Vec<&String> = mods.iter().filter(|m| !doc.contains(m)).collect();
    assert!(
        missing.is_empty(),
        "modules without a row in docs/architecture.md: {missing:?}"
    );
    let stale: Vec<&String> = doc.iter().filter(|d| !mods.contains(d)).collect();
    assert!(
        stale.is_empty(),
        "rows of docs/architecture.md naming no module of lib.rs: {stale:?}"
    );
}
