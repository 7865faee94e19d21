//! What a doc quotes: fenced code blocks (with their info string) and inline
//! code spans (with the prose that follows them), each with its line.
//! CommonMark parsing is pulldown-cmark's; this module only collects.

use std::ops::Range;
use std::path::{Path, PathBuf};

use pulldown_cmark::{CodeBlockKind, Event, Parser, Tag, TagEnd};

/// One markdown file.
#[derive(Clone, Debug)]
pub struct Doc {
    /// Where it was read from (as given).
    pub path: PathBuf,
    /// Its text.
    pub text: String,
}

/// A fenced code block.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Block {
    /// The info string after the fence (`toml goalkeeper`).
    pub info: String,
    /// The block's text.
    pub body: String,
    /// 1-based line of the opening fence.
    pub line: usize,
}

/// An inline code span.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Span {
    /// The code's text, without the backticks.
    pub code: String,
    /// 1-based line.
    pub line: usize,
    /// The prose right after the span, up to [`AFTER_CHARS`] characters (where
    /// a doc says `(default 1 s)`).
    pub after: String,
}

/// How much prose after a span is kept.
pub const AFTER_CHARS: usize = 60;

impl Doc {
    /// Reads a file.
    ///
    /// # Errors
    /// The file cannot be read.
    pub fn read(path: &Path) -> std::io::Result<Self> {
        Ok(Self {
            path: path.to_path_buf(),
            text: std::fs::read_to_string(path)?,
        })
    }

    /// A doc from text (tests).
    #[must_use]
    pub fn from_text(path: &str, text: &str) -> Self {
        Self {
            path: PathBuf::from(path),
            text: text.to_string(),
        }
    }

    /// 1-based line of a byte offset.
    #[must_use]
    pub fn line_of(&self, offset: usize) -> usize {
        self.text
            .get(..offset)
            .map_or(1, |t| t.bytes().filter(|&b| b == b'\n').count() + 1)
    }

    /// Every fenced code block.
    #[must_use]
    pub fn blocks(&self) -> Vec<Block> {
        let mut out = Vec::new();
        let mut open: Option<(String, usize, String)> = None;
        for (event, range) in Parser::new(&self.text).into_offset_iter() {
            match event {
                Event::Start(Tag::CodeBlock(CodeBlockKind::Fenced(info))) => {
                    open = Some((info.to_string(), self.line_of(range.start), String::new()));
                }
                Event::Text(t) => {
                    if let Some((_, _, body)) = open.as_mut() {
                        body.push_str(&t);
                    }
                }
                Event::End(TagEnd::CodeBlock) => {
                    if let Some((info, line, body)) = open.take() {
                        out.push(Block { info, body, line });
                    }
                }
                _ => {}
            }
        }
        out
    }

    /// Every inline code span, with the prose after it.
    #[must_use]
    pub fn spans(&self) -> Vec<Span> {
        Parser::new(&self.text)
            .into_offset_iter()
            .filter_map(|(event, range)| match event {
                Event::Code(code) => Some(Span {
                    code: code.to_string(),
                    line: self.line_of(range.start),
                    after: self.after(range),
                }),
                _ => None,
            })
            .collect()
    }

    fn after(&self, range: Range<usize>) -> String {
        self.text
            .get(range.end..)
            .unwrap_or("")
            .chars()
            .take(AFTER_CHARS)
            .collect::<String>()
            .replace('\n', " ")
    }
}

/// Reads every `*.md` directly in `dir`, sorted by name.
///
/// # Errors
/// The folder or a file cannot be read.
pub fn read_dir(dir: &Path) -> std::io::Result<Vec<Doc>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    paths.sort();
    paths.iter().map(|p| Doc::read(p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_and_spans_come_with_their_lines() {
        let doc = Doc::from_text(
            "x.md",
            "# T\n\nSee `a.b_s` (default 1 s) here.\n\n```toml goalkeeper\nx = 1\n```\n",
        );
        let spans = doc.spans();
        assert_eq!(spans.len(), 1);
        assert_eq!(spans[0].code, "a.b_s");
        assert_eq!(spans[0].line, 3);
        assert!(spans[0].after.starts_with(" (default 1 s)"));
        let blocks = doc.blocks();
        assert_eq!(
            blocks,
            vec![Block {
                info: "toml goalkeeper".into(),
                body: "x = 1\n".into(),
                line: 5
            }]
        );
    }
}
