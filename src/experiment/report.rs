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
    /// The seeds this section ran, as the summary's *seeds* column gives them: a count, and
    /// why when it is not the report's (e.g. "32: the paired comparison's minimum").
    pub seeds: String,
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

/// The report's opening, for a reader who has not read the chapter: what it claims, what
/// each measure means, and what the verdict words say.
pub const HOW_TO_READ: &str = "\
## How to read this report

**What the chapter claims.** A robot's perception can be a *Turing pattern*. A small grid of \
cells (4 × 4 here), two coupled layers of a reaction-diffusion cellular nonlinear network \
(RD-CNN), starts from values set by the robot's sensors and settles to one of a few stable \
patterns of on and off cells; the pattern is what the robot perceives. The robot learns, from a \
reward and without a teacher, how its sensors should set the grid and which action each pattern \
calls for. The chapter shows (1) why the network forms such patterns and which ones emerge \
(Table 7.1, Figs. 7.3–7.8); (2) a robot that learns to reach targets this way, with and without \
a contextual memory that replays what worked before (Table 7.2); (3) the SPARK architecture, \
where each pattern chooses a mix of three basic behaviours — a reflex, obstacle avoidance and \
steering towards a target's sound (phonotaxis) — and the learned mix beats a fixed and a random \
one (Table 7.3).

**Each section** quotes the chapter's numbers (*The chapter*), gives what this run computed \
(*Ours*), shows the figure, says in words where the two agree and where they differ \
(*Agreement*), and gives the command that recomputes that section alone (*Regenerate*). Numbers \
in parentheses such as (7.4) are the chapter's equation numbers.

**The measures.**

- *mean ± 95 % CI*: the mean over seeds (independent runs, each with its own random streams) \
and the half-width of its 95 % confidence interval (Student's t). An interval of ± 0.0 means \
every seed gave the same number: that run draws no random number that the seed changes (the \
fixed mix of Table 7.3 is one).
- *pattern code*: a settled grid written as a number, one bit per cell (bit c is cell c, row by \
row from the top left, set when the cell is on); 255 is the top two rows on, 65280 the bottom two.
- *γ*: the network's scale parameter; more grid modes are unstable, and more patterns possible, \
at γ = 20 than at γ = 5.
- *basins of attraction*: the regions of starting values that settle to the same pattern; their \
count is the number of distinct patterns a sweep of two inputs finds.
- *cycle* (Table 7.2): one search, from one target reached to the next. *Nsteps*: the mean number \
of actions per cycle. *Pnew*: the mean number of patterns per cycle that the robot had never \
seen. *Capped cycle*: a cycle that reached the action limit without finding its target; it \
counts at the limit. *Phase 1* is learning, *phase 2* a test in the learning arena, *phase 3* a \
test in an unknown arena.
- *pinned step*: an action of at least 1 px that moved the rover less than 1 px, because it stood \
against a wall or an obstacle.
- *actions per target*, *collisions per target* (Table 7.3): the actions taken to reach each of \
the test's targets, and those of them taken while touching an obstacle.
- *fixed*, *random*, *learned* (Table 7.3): the behaviours' weights are 1/3 each, drawn at \
random, or chosen by the learned network from the pattern.

**The verdicts.** *Identical*: the same numbers. *Agree*: the chapter's claim holds here, within \
the bounds the section states (for Table 7.3: learned needs at most 0.35× the fixed mix's \
actions and 0.25× its collisions, about twice the chapter's own ratios of 0.17× and 0.05×, and \
fewer of both than random with the two 95 % intervals apart). *Close*: the same shape, with the \
numbers off by the amount given. *Differ* or *not reproduced*: the claim does not hold in this \
run; the section gives the numbers, which way they went, and what we measured of why.
";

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
        md.push_str(HOW_TO_READ);
        md.push_str("\n## Summary\n\n");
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

    /// One row per section: its title (a link to the section when `links`), its seeds and the
    /// first two sentences of its verdict.
    pub fn summary_table(&self, links: bool) -> String {
        let mut md = String::from("| section | seeds | chapter vs ours |\n|---|---|---|\n");
        for s in &self.sections {
            let title = if links {
                format!("[{}](#{})", s.title, anchor(&s.title))
            } else {
                s.title.clone()
            };
            let _ = writeln!(
                md,
                "| {title} | {} | {} |",
                s.seeds,
                leading_sentences(&s.verdict, 2)
            );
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
                seeds: "8".into(),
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
        // The summary gives each section's seeds beside its verdict.
        assert!(md.contains("| section | seeds | chapter vs ours |"));
        assert!(md.contains("(#table-71--patterns) | 8 | They agree. More text. |"));
        // The opening explains the report before any result.
        let guide = md.find("## How to read this report").unwrap();
        assert!(guide < md.find("## Table 7.1").unwrap());
        for term in ["Nsteps", "Pnew", "pinned", "Capped cycle", "± 0.0", "0.35×"] {
            assert!(md[guide..].contains(term), "the guide defines {term}");
        }
        let dir = tempfile::tempdir().unwrap();
        r.write(dir.path()).unwrap();
        assert!(dir.path().join("REPORT.md").exists());
        assert!(!dir.path().join(".REPORT.md.partial").exists());
        assert!(crate::output::partials_of(&dir.path().join("REPORT.md")).is_empty());
    }
}
