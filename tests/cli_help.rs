//! The help and the docs say what the program does: every override has help
//! text, `--max-bad` means one thing in both commands, `.exr` is named
//! wherever formats are, and docs/cli.md lists each flag of each command.

use std::process::Command;

fn help(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(args)
        .arg("--help")
        .output()
        .unwrap();
    assert!(o.status.success());
    String::from_utf8(o.stdout).unwrap()
}

/// The help paragraph of `flag` (from its line to the next flag's), with
/// clap's line wrapping undone.
fn paragraph(help: &str, flag: &str) -> String {
    let start = help
        .lines()
        .position(|l| l.trim_start().starts_with(flag) || l.contains(&format!(", {flag}")))
        .unwrap_or_else(|| panic!("no {flag} in:\n{help}"));
    let lines: Vec<&str> = help.lines().collect();
    let mut out = vec![lines[start].trim()];
    for l in &lines[start + 1..] {
        let t = l.trim();
        if t.starts_with('-') || t.is_empty() {
            break;
        }
        out.push(t);
    }
    out.join(" ")
}

#[test]
fn every_override_has_help_text() {
    let render = help(&["render"]);
    for (flag, words) in [
        ("--width", "Image width in pixels, 1..=16384"),
        ("--height", "Image height in pixels, 1..=16384"),
        ("--depth", "Secondary-ray generations, 0..=16"),
        ("--samples", "supersampling grid per pixel, 1..=16"),
        ("--shadows", "none, solid, realistic or caustics"),
        ("--photons", "Photons per pass"),
        ("--cutoff", "path weight is below this"),
        ("--threads", "1..=256"),
    ] {
        let p = paragraph(&render, flag);
        assert!(p.contains(words), "{flag}: {p}");
    }
    // bench and check take the same overrides.
    for cmd in ["bench", "check"] {
        let p = paragraph(&help(&[cmd]), "--width");
        assert!(p.contains("Image width in pixels"), "{cmd}: {p}");
    }
}

#[test]
fn output_help_names_exr() {
    let p = paragraph(&help(&["render"]), "--output");
    assert!(p.contains("exr"), "{p}");
}

#[test]
fn quiet_help_says_notes_still_print() {
    let p = paragraph(&help(&["render"]), "--quiet");
    assert!(p.contains("notes and warnings still go to stderr"), "{p}");
}

#[test]
fn max_bad_means_one_thing_in_compare_and_check() {
    let meaning = "percentage (0..=100) of pixels is off by more than 1/255";
    for cmd in ["compare", "check"] {
        let p = paragraph(&help(&[cmd]), "--max-bad");
        assert!(p.contains(meaning), "{cmd}: {p}");
    }
    let o = Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(["compare", "a.png", "b.png", "--max-bad", "150"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--max-bad") && err.contains("0..=100"),
        "{err}"
    );
}

/// The long flags a command's help lists.
fn flags(help: &str) -> Vec<String> {
    let mut out: Vec<String> = help
        .split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']')
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .map(|w| w.split(['=', '<']).next().unwrap().to_string())
        .filter(|w| w != "--help" && w != "--version")
        .collect();
    out.sort();
    out.dedup();
    out
}

#[test]
fn docs_cli_lists_every_flag_of_every_command() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cli.md")).unwrap();
    for cmd in [
        "render", "shader", "compare", "zoom", "check", "bench", "gen", "merge",
    ] {
        let section_start = docs
            .find(&format!("## `vitrum {cmd}"))
            .unwrap_or_else(|| panic!("docs/cli.md has no section for {cmd}"));
        let rest = &docs[section_start + 3..];
        let section = &rest[..rest.find("\n## ").unwrap_or(rest.len())];
        for flag in flags(&help(&[cmd])) {
            assert!(
                section.contains(&format!("`{flag}")),
                "docs/cli.md's {cmd} section does not document {flag}"
            );
        }
    }
}

#[test]
fn docs_cli_says_render_picks_the_gpu_first() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cli.md")).unwrap();
    let at = docs.find("## `vitrum render`").unwrap();
    let intro = &docs[at..at + 400];
    assert!(
        intro.contains("GPU") && !intro.contains("with the CPU reference tracer and writes"),
        "{intro}"
    );
}
