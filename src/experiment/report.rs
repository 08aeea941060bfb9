//! The side-by-side report of `spark-rover reproduce`: one section per result of the chapter,
//! the chapter's number beside ours, the figure, a sentence on agreement, and the command that
//! regenerates just that section.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::error::Result;

/// The file `reproduce` writes beside REPORT.md with the block README.md shows between
/// `<!-- results:begin -->` and `<!-- results:end -->` (a test checks that they agree).
pub const README_RESULTS_FILE: &str = "README-results.md";

/// One result of the chapter.
#[derive(Debug, Clone, Serialize)]
pub struct Section {
    /// e.g. "Table 7.1 — pattern frequencies".
    pub title: String,
    /// What the chapter reports (Markdown).
    pub chapter: String,
    /// What we measured (Markdown, usually a table).
    pub ours: String,
    /// Figures, each with its own alt text.
    pub figures: Vec<Figure>,
    /// Where they agree and where they differ.
    pub verdict: String,
    /// The command that regenerates this section alone.
    pub command: String,
}

/// A figure of a section.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// Its path relative to the report's folder.
    pub file: String,
    /// Its alt text: what it shows, distinct for each figure of a report.
    pub alt: String,
}

impl Figure {
    /// The figure `file` with alt text `alt`.
    pub fn new(file: &str, alt: &str) -> Self {
        Self {
            file: file.to_string(),
            alt: alt.to_string(),
        }
    }
}

/// The figures of `list` (file, alt text) that exist in `dir`, in the list's order.
pub fn existing(dir: &Path, list: &[(&str, &str)]) -> Vec<Figure> {
    list.iter()
        .filter(|(f, _)| dir.join(f).exists())
        .map(|(f, alt)| Figure::new(f, alt))
        .collect()
}

/// The whole report.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Report {
    pub sections: Vec<Section>,
    /// Lines for the report's opening: how it was made.
    pub preamble: Vec<String>,
}

impl Report {
    /// The report as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut md = String::from("# spark-rover: the chapter, reproduced\n\n");
        for line in &self.preamble {
            let _ = writeln!(md, "{line}");
        }
        md.push('\n');
        md.push_str(&self.summary_table(true));
        md.push('\n');
        for s in &self.sections {
            let _ = writeln!(md, "## {}\n", s.title);
            let _ = writeln!(md, "**The chapter.** {}\n", s.chapter);
            let _ = writeln!(md, "**Ours.**\n\n{}\n", s.ours);
            for f in &s.figures {
                let _ = writeln!(md, "![{}]({})\n", f.alt, f.file);
            }
            let _ = writeln!(md, "**Agreement.** {}\n", s.verdict);
            let _ = writeln!(md, "Regenerate: `{}`\n", s.command);
        }
        md
    }

    /// One row per section: its title (a link to the section when `links`) and the first two
    /// sentences of its verdict.
    pub fn summary_table(&self, links: bool) -> String {
        let mut md = String::from("| section | chapter vs ours |\n|---|---|\n");
        for s in &self.sections {
            let title = if links {
                format!("[{}](#{})", s.title, anchor(&s.title))
            } else {
                s.title.clone()
            };
            let _ = writeln!(md, "| {title} | {} |", leading_sentences(&s.verdict, 2));
        }
        md
    }

    /// The block README.md shows between its `results` markers ([`README_RESULTS_FILE`]): the
    /// preamble's first line and the summary table, without links.
    pub fn readme_block(&self) -> String {
        let mut md = String::new();
        if let Some(first) = self.preamble.first() {
            let _ = writeln!(md, "{first}\n");
        }
        md.push_str(&self.summary_table(false));
        md
    }

    /// Write `DIR/REPORT.md` and `DIR/README-results.md` (through temporary files, so a
    /// failure leaves no half report); existing ones are never replaced: `reproduce` writes
    /// into a fresh staging folder ([`crate::output::Staged`]) whose commit applies `--force`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = dir.join("REPORT.md");
        crate::output::write_atomic(&path, false, self.to_markdown().as_bytes())?;
        crate::output::write_atomic(
            &dir.join(README_RESULTS_FILE),
            false,
            self.readme_block().as_bytes(),
        )
    }
}

/// GitHub-style anchor of a heading.
fn anchor(title: &str) -> String {
    title
        .to_lowercase()
        .chars()
        .filter_map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                Some(c)
            } else if c == ' ' {
                Some('-')
            } else {
                None
            }
        })
        .collect()
}

/// The first `n` sentences of `s` (a sentence ends at ". ").
fn leading_sentences(s: &str, n: usize) -> String {
    let mut end = 0;
    for _ in 0..n {
        match s[end..].find(". ") {
            Some(i) => end += i + 2,
            None => return s.to_string(),
        }
    }
    s[..end].trim_end().to_string()
}

/// A Markdown table from a header and rows.
pub fn markdown_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut t = format!(
        "| {} |\n|{}\n",
        header.join(" | "),
        "---|".repeat(header.len())
    );
    for r in rows {
        let _ = writeln!(t, "| {} |", r.join(" | "));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leading_sentences_stop_after_n() {
        assert_eq!(leading_sentences("A 0.5 b. C d. E.", 2), "A 0.5 b. C d.");
        assert_eq!(leading_sentences("One. Two.", 2), "One. Two.");
        assert_eq!(leading_sentences("Only one", 2), "Only one");
    }

    #[test]
    fn markdown_has_every_section_with_its_command() {
        let r = Report {
            preamble: vec!["made by a test".into()],
            sections: vec![Section {
                title: "Table 7.1 — patterns".into(),
                chapter: "four patterns at ≈ 25 %".into(),
                ours: markdown_table(&["code", "%"], &[vec!["255".into(), "23.8".into()]]),
                figures: vec![Figure::new("fig.png", "Fig. 1: patterns")],
                verdict: "They agree. More text.".into(),
                command: "spark-rover turing table".into(),
            }],
        };
        let md = r.to_markdown();
        assert!(md.contains("## Table 7.1 — patterns"));
        assert!(md.contains("| 255 | 23.8 |"));
        assert!(md.contains("![Fig. 1: patterns](fig.png)"));
        assert!(md.contains("`spark-rover turing table`"));
        assert!(md.contains("(#table-71--patterns)"));
        let dir = tempfile::tempdir().unwrap();
        r.write(dir.path()).unwrap();
        assert!(dir.path().join("REPORT.md").exists());
        assert!(!dir.path().join(".REPORT.md.partial").exists());
        assert!(crate::output::partials_of(&dir.path().join("REPORT.md")).is_empty());
    }
}
