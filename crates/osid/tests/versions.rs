//! One version source: `[workspace.package] version` in the root Cargo.toml. The `version` of
//! every osid crate in `[workspace.dependencies]` (what a published crate's dependency on its
//! sibling says) must be the same, every crate must inherit it, and the wheel
//! (py/pyproject.toml) must take it from Cargo through maturin.
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read_toml(path: &Path) -> toml::Table {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.parse().unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn workspace() -> toml::Table {
    read_toml(&root().join("Cargo.toml"))["workspace"].as_table().unwrap().clone()
}

fn workspace_version(ws: &toml::Table) -> String {
    ws["package"]["version"].as_str().expect("[workspace.package] version").to_string()
}

#[test]
fn workspace_dependencies_of_osid_crates_have_the_workspace_version() {
    let ws = workspace();
    let version = workspace_version(&ws);
    let deps = ws["dependencies"].as_table().unwrap();
    let osid: Vec<_> = deps.iter().filter(|(name, _)| name.as_str() == "osid" || name.starts_with("osid-")).collect();
    assert!(osid.len() >= 10, "expected the osid crates in [workspace.dependencies], found {}", osid.len());
    for (name, dep) in osid {
        let v = dep.get("version").and_then(|v| v.as_str());
        assert_eq!(v, Some(version.as_str()), "[workspace.dependencies] {name}: version {v:?}, workspace.package.version {version:?}");
    }
}

#[test]
fn every_member_inherits_the_workspace_version() {
    let ws = workspace();
    for member in ws["members"].as_array().unwrap() {
        let dir = root().join(member.as_str().unwrap());
        let manifest = read_toml(&dir.join("Cargo.toml"));
        let v = &manifest["package"]["version"];
        let inherited = v.as_table().and_then(|t| t.get("workspace")).and_then(|w| w.as_bool()) == Some(true);
        assert!(inherited, "{}: version = {v} (should be version.workspace = true)", dir.display());
    }
}

#[test]
fn pyproject_takes_its_version_from_cargo() {
    let py = read_toml(&root().join("py/pyproject.toml"));
    let project = py["project"].as_table().unwrap();
    assert!(project.get("version").is_none(), "py/pyproject.toml sets [project] version: it must come from Cargo");
    let dynamic = project.get("dynamic").and_then(|d| d.as_array()).expect("[project] dynamic");
    assert!(dynamic.iter().any(|d| d.as_str() == Some("version")), "[project] dynamic must list \"version\"");
    assert_eq!(py["build-system"]["build-backend"].as_str(), Some("maturin"));
}
