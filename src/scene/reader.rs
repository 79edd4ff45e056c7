//! A small walker over TOML with spans: typed getters that know their key path
//! and source line, and tables that refuse keys nobody asked for.

use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::BTreeSet;

use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

use super::{SceneError, suggest};

/// Where a value sits: its key path (`objects[3].axes`) and its source line.
#[derive(Clone, Debug)]
pub struct Loc<'s> {
    pub path: String,
    pub line: Option<usize>,
    src: &'s Source,
}

#[derive(Debug)]
/// The scene text, kept to turn byte spans into 1-based line numbers.
pub struct Source {
    line_starts: Vec<usize>,
}

impl Source {
    pub fn new(text: &str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Self { line_starts }
    }

    pub fn line_of(&self, offset: usize) -> usize {
        match self.line_starts.binary_search(&offset) {
            Ok(i) => i + 1,
            Err(i) => i,
        }
    }
}

impl<'s> Loc<'s> {
    pub fn error(&self, message: impl Into<String>) -> SceneError {
        SceneError::at(self.path.clone(), self.line, message)
    }

    fn child(&self, key: &str, span: std::ops::Range<usize>) -> Loc<'s> {
        let path = if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        };
        Loc {
            path,
            line: Some(self.src.line_of(span.start)),
            src: self.src,
        }
    }

    fn index(&self, i: usize, span: std::ops::Range<usize>) -> Loc<'s> {
        Loc {
            path: format!("{}[{i}]", self.path),
            line: Some(self.src.line_of(span.start)),
            src: self.src,
        }
    }
}

/// One TOML value with its location.
pub struct Node<'a, 's> {
    pub loc: Loc<'s>,
    value: &'a DeValue<'a>,
}

/// A TOML table that records which keys were read, so the rest are errors.
pub struct Table<'a, 's> {
    pub loc: Loc<'s>,
    table: &'a DeTable<'a>,
    used: RefCell<BTreeSet<String>>,
}

pub fn parse_document(text: &str) -> Result<Spanned<DeTable<'_>>, SceneError> {
    DeTable::parse(text).map_err(|e| {
        let src = Source::new(text);
        let line = e.span().map(|s| src.line_of(s.start));
        SceneError::at(
            String::new(),
            line,
            format!("invalid TOML: {}", e.message()),
        )
    })
}

pub fn root<'a, 's>(doc: &'a Spanned<DeTable<'a>>, src: &'s Source) -> Table<'a, 's> {
    Table {
        loc: Loc {
            path: String::new(),
            line: None,
            src,
        },
        table: doc.get_ref(),
        used: RefCell::new(BTreeSet::new()),
    }
}

fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

impl<'a, 's> Table<'a, 's> {
    /// The value at `key`, if present; marks the key as known.
    pub fn get(&self, key: &str) -> Option<Node<'a, 's>> {
        self.used.borrow_mut().insert(key.to_string());
        self.table.get_key_value(key).map(|(k, v)| Node {
            loc: self.loc.child(key, k.span()),
            value: v.get_ref(),
        })
    }

    /// The value at `key`, or an error. When the table has a key nobody
    /// asked for that looks like a misspelling of `key`, that key is the
    /// error: it is the one to fix.
    pub fn require(&self, key: &str) -> Result<Node<'a, 's>, SceneError> {
        self.get(key).ok_or_else(|| {
            let used = self.used.borrow();
            let unread = self.table.iter().find(|(k, _)| {
                let name: &str = k.get_ref().as_ref();
                !used.contains(name) && suggest::nearest(name, [key]).is_some()
            });
            if let Some((k, _)) = unread {
                return self
                    .loc
                    .child(k.get_ref(), k.span())
                    .error(format!("unknown key; did you mean `{key}`?"));
            }
            let path = if self.loc.path.is_empty() {
                key.to_string()
            } else {
                format!("{}.{key}", self.loc.path)
            };
            SceneError::at(path, self.loc.line, "required key is missing")
        })
    }

    /// Refuses, before anything is read, a key not in `known`: at the top
    /// of a file a misspelt table is the error to report, not the missing
    /// table it was meant to be.
    pub fn refuse_unknown(&self, known: &[&str]) -> Result<(), SceneError> {
        for (k, _) in self.table.iter() {
            let name: &str = k.get_ref().as_ref();
            if !known.contains(&name) {
                return Err(self.unknown(name, k.span(), known.iter().copied()));
            }
        }
        Ok(())
    }

    fn unknown<'k>(
        &self,
        name: &str,
        span: std::ops::Range<usize>,
        known: impl IntoIterator<Item = &'k str>,
    ) -> SceneError {
        let known: Vec<&str> = known.into_iter().collect();
        let hint = match suggest::nearest(name, known.iter().copied()) {
            Some(c) => format!("; did you mean `{c}`?"),
            None => format!(" (known keys here: {})", known.join(", ")),
        };
        self.loc
            .child(name, span)
            .error(format!("unknown key{hint}"))
    }

    pub fn contains(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// Every key of the table, in source order of the map (sorted by name).
    pub fn keys(&self) -> impl Iterator<Item = &'a str> {
        self.table.keys().map(|k| k.get_ref().as_ref())
    }

    /// Refuses any key that no getter asked for.
    pub fn finish(&self) -> Result<(), SceneError> {
        let used = self.used.borrow();
        for (k, _) in self.table.iter() {
            let name: &str = k.get_ref().as_ref();
            if !used.contains(name) {
                return Err(self.unknown(name, k.span(), used.iter().map(String::as_str)));
            }
        }
        Ok(())
    }
}

impl<'a, 's> Node<'a, 's> {
    pub fn error(&self, message: impl Into<String>) -> SceneError {
        self.loc.error(message)
    }

    fn wrong(&self, expected: &str) -> SceneError {
        self.error(format!(
            "expected {expected}, found {}",
            type_name(self.value)
        ))
    }

    pub fn table(&self) -> Result<Table<'a, 's>, SceneError> {
        match self.value {
            DeValue::Table(t) => Ok(Table {
                loc: self.loc.clone(),
                table: t,
                used: RefCell::new(BTreeSet::new()),
            }),
            _ => Err(self.wrong("a table")),
        }
    }

    pub fn is_array(&self) -> bool {
        matches!(self.value, DeValue::Array(_))
    }

    pub fn array(&self) -> Result<Vec<Node<'a, 's>>, SceneError> {
        match self.value {
            DeValue::Array(a) => Ok(self.items(a)),
            _ => Err(self.wrong("an array")),
        }
    }

    fn items(&self, a: &'a DeArray<'a>) -> Vec<Node<'a, 's>> {
        a.iter()
            .enumerate()
            .map(|(i, v)| Node {
                loc: self.loc.index(i, v.span()),
                value: v.get_ref(),
            })
            .collect()
    }

    pub fn str(&self) -> Result<&'a str, SceneError> {
        match self.value {
            DeValue::String(s) => Ok(match s {
                Cow::Borrowed(b) => b,
                Cow::Owned(o) => o.as_str(),
            }),
            _ => Err(self.wrong("a string")),
        }
    }

    pub fn bool(&self) -> Result<bool, SceneError> {
        match self.value {
            DeValue::Boolean(b) => Ok(*b),
            _ => Err(self.wrong("a boolean")),
        }
    }

    /// A finite number; integers are accepted where floats are expected.
    pub fn f64(&self) -> Result<f64, SceneError> {
        let v = match self.value {
            DeValue::Float(f) => f
                .as_str()
                .parse::<f64>()
                .map_err(|_| self.error("not a valid number"))?,
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .map_err(|_| self.error("integer out of range"))?
                as f64,
            _ => return Err(self.wrong("a number")),
        };
        if !v.is_finite() {
            return Err(self.error("must be a finite number"));
        }
        Ok(v)
    }

    /// A non-negative whole number (integers only).
    pub fn u64(&self) -> Result<u64, SceneError> {
        match self.value {
            DeValue::Integer(i) => {
                let v = i64::from_str_radix(i.as_str(), i.radix())
                    .map_err(|_| self.error("integer out of range"))?;
                u64::try_from(v).map_err(|_| self.error("must be >= 0"))
            }
            _ => Err(self.wrong("an integer")),
        }
    }

    /// An array of exactly `N` finite numbers.
    pub fn f64s<const N: usize>(&self) -> Result<[f64; N], SceneError> {
        let items = self.array()?;
        if items.len() != N {
            return Err(self.error(format!("expected {N} numbers, found {}", items.len())));
        }
        let mut out = [0.0; N];
        for (o, item) in out.iter_mut().zip(&items) {
            *o = item.f64()?;
        }
        Ok(out)
    }
}
