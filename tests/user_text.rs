//! What users read names features, not the project's issue numbers (users
//! have no "issue 14"): README.md, BENCHMARKS.md, docs/*.md, the shipped
//! scenes (whose comments `vitrum scene NAME` prints), the string literals
//! of src/ (messages, help, notes) and, as the project's files speak of the
//! project only, the comments of src/ and shaders/.

use std::path::{Path, PathBuf};

/// The first issue-number mention in `text` ("issue 13", "Issue #13",
/// "issues 11 and 12", also across a line break), as its byte offset and
/// the words matched.
fn issue_number(text: &str) -> Option<(usize, String)> {
    let lower = text.to_ascii_lowercase();
    let b = lower.as_bytes();
    let mut from = 0;
    while let Some(i) = lower[from..].find("issue") {
        let start = from + i;
        from = start + 1;
        // A whole word: "tissue 3" is not one.
        if start > 0 && (b[start - 1].is_ascii_alphanumeric() || b[start - 1] == b'_') {
            continue;
        }
        let mut j = start + "issue".len();
        if j < b.len() && b[j] == b's' {
            j += 1;
        }
        let mut k = j;
        while k < b.len() && matches!(b[k], b' ' | b'\t' | b'\n' | b'\r' | b'/' | b'*' | b'\\') {
            k += 1;
        }
        if k < b.len() && b[k] == b'#' {
            k += 1;
        }
        let digits = k;
        while k < b.len() && b[k].is_ascii_digit() {
            k += 1;
        }
        if k > digits {
            return Some((
                start,
                text[start..k]
                    .split_whitespace()
                    .collect::<Vec<_>>()
                    .join(" "),
            ));
        }
    }
    None
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset].matches('\n').count() + 1
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Files in `dir` (not below it) whose name ends in `ext`.
fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.to_string_lossy().ends_with(ext))
        .collect();
    out.sort();
    out
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn shown(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// A stretch of a Rust file (a slice of it): a string literal's body or a
/// comment.
#[derive(Debug, PartialEq)]
enum Piece<'a> {
    Literal(&'a str),
    Comment(&'a str),
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// The string literals (plain, byte, raw, C) and comments of Rust source,
/// told apart from char literals and lifetimes.
fn pieces(src: &str) -> Vec<Piece<'_>> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    // The start and end of the last run of line comments.
    let mut run: Option<(usize, usize)> = None;
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            let end = src[i..].find('\n').map_or(b.len(), |n| i + n);
            // Line comments one under another are one text ("issue" at the
            // end of one line, its number on the next).
            match run {
                Some((start, last)) if src[last..i].trim().is_empty() => {
                    out.pop();
                    out.push(Piece::Comment(&src[start..end]));
                    run = Some((start, end));
                }
                _ => {
                    out.push(Piece::Comment(&src[i..end]));
                    run = Some((i, end));
                }
            }
            i = end;
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let (start, mut depth) = (i, 0);
            while i < b.len() {
                if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(Piece::Comment(&src[start..i]));
        } else if c == b'"' {
            let start = i;
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            out.push(Piece::Literal(&src[start + 1..i.min(b.len())]));
            i += 1;
        } else if (c == b'r' || c == b'b' || c == b'c') && (i == 0 || !is_ident(b[i - 1])) {
            // A prefixed literal: b"..", c"..", r#".."#, br".." and so on.
            let mut j = i + 1;
            if c != b'r' && b.get(j) == Some(&b'r') {
                j += 1;
            }
            let raw = c == b'r' || b[j - 1] == b'r';
            let hashes = b[j..].iter().take_while(|&&h| h == b'#').count();
            if raw && b.get(j + hashes) == Some(&b'"') {
                let body = j + hashes + 1;
                let close = format!("\"{}", "#".repeat(hashes));
                let end = src[body..].find(&close).map_or(b.len(), |n| body + n);
                out.push(Piece::Literal(&src[body..end]));
                i = (end + close.len()).min(b.len());
            } else if !raw && b.get(j) == Some(&b'"') {
                // Let the plain-string branch read it.
                i = j;
            } else {
                while i < b.len() && is_ident(b[i]) {
                    i += 1;
                }
            }
        } else if c == b'\'' {
            // A char literal ('x', '\n', '\u{..}', '"') or a lifetime ('a).
            if b.get(i + 1) == Some(&b'\\') {
                // The escaped character is ASCII: the closing quote is after it.
                let end = src[i + 3..].find('\'').map_or(b.len(), |n| i + 3 + n);
                i = end + 1;
            } else {
                let next = src[i + 1..].chars().next().map_or(1, char::len_utf8);
                if b.get(i + 1 + next) == Some(&b'\'') {
                    i += next + 2;
                } else {
                    i += 1;
                }
            }
        } else if is_ident(c) {
            while i < b.len() && is_ident(b[i]) {
                i += 1;
            }
        } else {
            i += 1;
        }
    }
    out
}

#[test]
fn the_finder_finds_what_it_should() {
    for text in [
        "issue 13",
        "before Issue #14 landed",
        "issues 11 and 12",
        "(named --tile before issue\n  13)",
        "/// before issue\n/// 14, or",
        "Issue 14's settings",
        "a message before issue \\\n     14 went in",
    ] {
        assert!(issue_number(text).is_some(), "{text:?}");
    }
    for text in [
        "a tissue 3",
        "the issue's first idea",
        "issue: 3",
        "no issues",
    ] {
        assert_eq!(issue_number(text), None, "{text:?}");
    }
}

#[test]
fn the_lexer_tells_literals_from_comments_chars_and_lifetimes() {
    let src = r####"fn f<'a>(x: &'a str) -> char { let q = '"'; let e = '\''; // note "x"
        let s = "say \"issue\" here"; let r = r#"raw "quoted""#; let b = b"bytes"; '\u{1F600}' }
        /* block /* nested */ still */ let t = br##"x"##;
        // one
        // two
        x(); // three"####;
    let got = pieces(src);
    let literals: Vec<&str> = got
        .iter()
        .filter_map(|p| match p {
            Piece::Literal(s) => Some(*s),
            Piece::Comment(_) => None,
        })
        .collect();
    let comments: Vec<&str> = got
        .iter()
        .filter_map(|p| match p {
            Piece::Comment(s) => Some(*s),
            Piece::Literal(_) => None,
        })
        .collect();
    assert_eq!(
        literals,
        [r#"say \"issue\" here"#, r#"raw "quoted""#, "bytes", "x"]
    );
    assert_eq!(
        comments,
        [
            r#"// note "x""#,
            "/* block /* nested */ still */",
            "// one\n        // two",
            "// three",
        ]
    );
}

/// README, BENCHMARKS, the docs and the shipped scenes.
#[test]
fn the_docs_and_scenes_name_no_issue_numbers() {
    let root = root();
    let mut paths = vec![root.join("README.md"), root.join("BENCHMARKS.md")];
    paths.extend(files(&root.join("docs"), ".md"));
    paths.extend(files(&root.join("scenes"), ".toml"));
    let mut found = Vec::new();
    for path in &paths {
        let text = read(path);
        let mut from = 0;
        while let Some((at, words)) = issue_number(&text[from..]) {
            found.push(format!(
                "{}:{}: \"{words}\"",
                shown(path),
                line_of(&text, from + at)
            ));
            from += at + 1;
        }
    }
    assert!(
        found.is_empty(),
        "users have no such issues: say what the feature is instead\n{}",
        found.join("\n")
    );
}

/// The messages, help and notes of src/, and its comments and the
/// shaders' (the project's files speak of the project only).
#[test]
fn the_sources_name_no_issue_numbers() {
    let root = root();
    let mut paths = Vec::new();
    rust_files(&root.join("src"), &mut paths);
    assert!(paths.len() > 10, "src/ read: {}", paths.len());
    let mut found = Vec::new();
    for path in &paths {
        let text = read(path);
        for piece in pieces(&text) {
            let (kind, body) = match piece {
                Piece::Literal(s) => ("string", s),
                Piece::Comment(s) => ("comment", s),
            };
            if let Some((i, words)) = issue_number(body) {
                let body_at = body.as_ptr() as usize - text.as_ptr() as usize;
                found.push(format!(
                    "{}:{}: {kind} \"{words}\"",
                    shown(path),
                    line_of(&text, body_at + i)
                ));
            }
        }
    }
    for path in files(&root.join("shaders"), ".wgsl")
        .into_iter()
        .chain(files(&root.join("shaders/shared"), ".wgsl"))
    {
        let text = read(&path);
        if let Some((at, words)) = issue_number(&text) {
            found.push(format!(
                "{}:{}: \"{words}\"",
                shown(&path),
                line_of(&text, at)
            ));
        }
    }
    assert!(
        found.is_empty(),
        "users have no such issues: say what the feature is instead\n{}",
        found.join("\n")
    );
}
