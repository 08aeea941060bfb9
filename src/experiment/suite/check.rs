use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::load::{bad, resolve};
use super::{Blessed, Counts, Difference, Suite, SuiteCheck, SuiteGolden};
use crate::error::{Error, Result};
use crate::output::parent_of;

/// Every count of `now` that differs from `golden`, by episode then field; an episode on one
/// side only is one row with field `episode`.
pub fn differences(
    golden: &BTreeMap<String, Counts>,
    now: &BTreeMap<String, Counts>,
) -> Vec<Difference> {
    let keys: BTreeSet<&String> = golden.keys().chain(now.keys()).collect();
    let mut out = Vec::new();
    for k in keys {
        let row = |field: &str, expected: String, got: String| Difference {
            episode: k.clone(),
            field: field.to_string(),
            expected,
            got,
        };
        match (golden.get(k), now.get(k)) {
            (Some(g), Some(n)) => {
                for (field, e, v) in [
                    ("ticks", g.ticks, n.ticks),
                    ("targets_found", g.targets_found, n.targets_found),
                    ("collisions", g.collisions, n.collisions),
                    ("contact_starts", g.contact_starts, n.contact_starts),
                ] {
                    if e != v {
                        out.push(row(field, e.to_string(), v.to_string()));
                    }
                }
                // One row for the per-target list: its first difference, and how many.
                let (gp, np) = (&g.collisions_per_target, &n.collisions_per_target);
                let differing: Vec<usize> = (0..gp.len().max(np.len()))
                    .filter(|&i| gp.get(i) != np.get(i))
                    .collect();
                if let Some(&i) = differing.first() {
                    let show = |x: Option<&u64>| x.map_or("none".to_string(), u64::to_string);
                    let field = if differing.len() == 1 {
                        format!("collisions_per_target[{i}]")
                    } else {
                        format!(
                            "collisions_per_target[{i}] (first of {} entries that differ)",
                            differing.len()
                        )
                    };
                    out.push(row(&field, show(gp.get(i)), show(np.get(i))));
                }
            }
            (Some(_), None) => out.push(row("episode", "present".into(), "missing".into())),
            (None, Some(_)) => out.push(row("episode", "missing".into(), "present".into())),
            (None, None) => {}
        }
    }
    out
}

/// Load the suite file `suite`, resolving its paths, for bless and check.
fn open(suite: &Path) -> Result<(Suite, PathBuf, PathBuf)> {
    let s = Suite::load(suite)?;
    let golden = s.golden_path(suite);
    Ok((s, parent_of(suite), golden))
}

/// Check that the golden file `golden` of `suite` is no input of it (the output policy).
fn check_outputs(s: &Suite, suite: &Path, base: &Path, golden: &Path) -> Result<()> {
    let mut outputs = crate::output::Outputs::new(true)
        .input(Some(suite))
        .file(Some(golden));
    let arenas = s.arena_paths(base);
    for a in &arenas {
        outputs = outputs.input(Some(a));
    }
    let brains: Vec<PathBuf> = s
        .controllers
        .iter()
        .flat_map(|c| c.brain.iter().chain(c.params.iter()))
        .map(|p| resolve(base, p))
        .collect();
    for b in &brains {
        outputs = outputs.input(Some(b));
    }
    outputs.check()
}

/// Run every episode of the suite file `suite` and write their counts to its golden file
/// (replacing it, through a temporary file renamed when complete; its folder is made if
/// missing).
pub fn bless_suite(suite: impl AsRef<Path>) -> Result<Blessed> {
    let suite = suite.as_ref();
    let (s, base, golden) = open(suite)?;
    // The golden file's folder is made if missing, and proved writable before any work.
    crate::output::prepare_dir(&parent_of(&golden))?;
    check_outputs(&s, suite, &base, &golden)?;
    let episodes = s.run(suite, &base)?;
    let doc = SuiteGolden {
        suite: super::load::relative_to(&parent_of(&golden), suite),
        episodes,
    };
    let text =
        serde_json::to_string_pretty(&doc).map_err(|e| Error::Io(std::io::Error::other(e)))?;
    crate::output::write_atomic(&golden, true, (text + "\n").as_bytes())?;
    Ok(Blessed {
        suite: suite.to_path_buf(),
        golden,
        episodes: doc.episodes.len(),
    })
}

/// Read a suite's golden file.
pub fn load_golden(golden: &Path) -> Result<SuiteGolden> {
    let text = crate::input::read_text(golden).map_err(|source| Error::Unreadable {
        path: golden.to_path_buf(),
        source,
    })?;
    let mut de = serde_json::Deserializer::from_str(&text);
    let doc: SuiteGolden = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        bad(
            golden,
            path,
            format!("not a suite golden file: {}", e.inner()),
        )
    })?;
    de.end()
        .map_err(|e| bad(golden, "(end)", format!("not a suite golden file: {e}")))?;
    Ok(doc)
}

/// Run every episode of the suite file `suite` again and compare each count with its golden
/// file. `Ok` whether or not the counts match ([`SuiteCheck::passed`]); `Err` for a bad suite
/// or golden file, or a failure while running.
pub fn check_suite(suite: impl AsRef<Path>) -> Result<SuiteCheck> {
    let suite = suite.as_ref();
    let (s, base, golden) = open(suite)?;
    let ready = s.ready(suite, &base)?;
    if !golden.exists() {
        return Err(bad(
            suite,
            "golden",
            format!(
                "{} does not exist: bless the suite first (spark-rover regress bless --suite {})",
                golden.display(),
                suite.display()
            ),
        ));
    }
    let expected = load_golden(&golden)?;
    let now = ready.run()?;
    let differences = differences(&expected.episodes, &now);
    let failed: BTreeSet<&str> = differences.iter().map(|d| d.episode.as_str()).collect();
    Ok(SuiteCheck {
        suite: suite.to_path_buf(),
        golden,
        episodes: now.len(),
        matching: now.keys().filter(|k| !failed.contains(k.as_str())).count(),
        differences,
    })
}
