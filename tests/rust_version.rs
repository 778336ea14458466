//! Cargo.toml's `rust-version` is the truth: the highest that the locked dependencies declare
//! (no lower, or a user's older compiler fails on a dependency; no higher, or it refuses what
//! works), and the README says the same.

use std::process::Command;

/// "1.88.0" or "1.88" as (1, 88, 0).
fn version(text: &str) -> (u32, u32, u32) {
    let mut parts = text.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
    (
        parts.next().unwrap_or(0),
        parts.next().unwrap_or(0),
        parts.next().unwrap_or(0),
    )
}

#[test]
fn rust_version_is_the_highest_the_locked_dependencies_need() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--locked", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let metadata: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let resolved: Vec<&str> = metadata["resolve"]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|n| n["id"].as_str())
        .collect();
    let root = metadata["resolve"]["root"].as_str().unwrap();
    let mut needed = ((0, 0, 0), String::new());
    let mut ours = None;
    for package in metadata["packages"].as_array().unwrap() {
        let id = package["id"].as_str().unwrap();
        let Some(declared) = package["rust_version"].as_str() else {
            continue;
        };
        if id == root {
            ours = Some(declared.to_string());
        } else if resolved.contains(&id) && version(declared) > needed.0 {
            needed = (
                version(declared),
                format!("{} {declared}", package["name"].as_str().unwrap()),
            );
        }
    }
    let ours = ours.expect("Cargo.toml declares rust-version");
    let ((major, minor, _), by) = &needed;
    assert_eq!(
        version(&ours),
        needed.0,
        "rust-version is {ours}, but the locked dependencies need {major}.{minor} ({by})"
    );
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let (major, minor, _) = version(&ours);
    assert!(
        readme.contains(&format!("Rust {major}.{minor} or newer")),
        "the README's prerequisites should say Rust {major}.{minor} or newer"
    );
}
