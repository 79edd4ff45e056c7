//! The rendering model is docs/model.md: every `docs/model.md §N` cited in
//! the code, shaders, tests and docs, and every link to one of its
//! anchors, names a section that exists; nothing cites the old contract.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every text file below the folders that may cite the model.
fn files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| {
                ["rs", "wgsl", "md", "toml", "sh", "pov"].contains(&x.to_str().unwrap())
            }) {
                out.push(p);
            }
        }
    }
    let mut out = vec![root().join("README.md"), root().join("BENCHMARKS.md")];
    for dir in [
        "src", "shaders", "tests", "docs", "benches", "scenes", "examples", "fuzz",
    ] {
        walk(&root().join(dir), &mut out);
    }
    // This file spells out the patterns it looks for.
    out.retain(|p| !p.ends_with("tests/model_citations.rs"));
    out
}

/// The section numbers of docs/model.md (`## 5. ...` gives "5", `### 5.2 ...` "5.2").
fn sections(model: &str) -> BTreeSet<String> {
    model
        .lines()
        .filter(|l| l.starts_with("## ") || l.starts_with("### "))
        .filter_map(|l| l.split_whitespace().nth(1))
        .map(|n| n.trim_end_matches('.').to_string())
        .filter(|n| n.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .collect()
}

/// GitHub's anchor of a heading: lowercase, punctuation dropped, spaces to `-`.
fn anchor(heading: &str) -> String {
    heading
        .trim_start_matches('#')
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

fn model() -> String {
    std::fs::read_to_string(root().join("docs/model.md")).unwrap()
}

#[test]
fn the_model_keeps_its_numbered_sections() {
    let s = sections(&model());
    for n in 1..=8 {
        assert!(
            s.contains(&n.to_string()),
            "docs/model.md has no section {n}"
        );
    }
}

#[test]
fn every_cited_section_exists() {
    let known = sections(&model());
    let mut cited = 0;
    for file in files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (i, line) in text.lines().enumerate() {
            for part in line.split("model.md §").skip(1) {
                let n: String = part
                    .chars()
                    .take_while(|c| c.is_ascii_digit() || *c == '.')
                    .collect();
                let n = n.trim_end_matches('.');
                cited += 1;
                assert!(
                    known.contains(n),
                    "{}:{}: cites docs/model.md §{n}, which does not exist",
                    file.display(),
                    i + 1
                );
            }
        }
    }
    assert!(cited > 50, "the code cites the model ({cited} citations)");
}

#[test]
fn every_link_into_the_model_names_a_heading() {
    let anchors: BTreeSet<String> = model()
        .lines()
        .filter(|l| l.starts_with('#'))
        .map(anchor)
        .collect();
    for file in files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for part in text.split("model.md#").skip(1) {
            let a: String = part
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '-' || *c == '_')
                .collect();
            assert!(
                anchors.contains(&a),
                "{}: links to model.md#{a}, which is no heading",
                file.display()
            );
        }
    }
}

/// The old contract's name, spelt so that this file does not match it.
const OLD_CONTRACT: &str = concat!("SP", "EC");

#[test]
fn nothing_cites_the_old_contract() {
    for file in files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (i, line) in text.lines().enumerate() {
            assert!(
                !line.contains(OLD_CONTRACT),
                "{}:{}: {line}",
                file.display(),
                i + 1
            );
        }
    }
}
