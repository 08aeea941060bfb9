//! Behaviours by name: the registry of the built-ins and of behaviours a user's program adds
//! ([`register_behaviour`]), and a [`BehaviourSet`], the names of the behaviours one controller
//! modulates, in order.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, OnceLock, RwLock};

use serde::{Deserialize, Serialize};

use super::builtin::{AntiPhonotaxis, Avoidance, Optomotor, Phonotaxis, Wander};
use super::params::BehaviourParams;
use super::traits::Behaviour;
use crate::error::{Error, Result};

/// Builds one behaviour for a run: from the behaviours' constants and the run's seed (a
/// behaviour with randomness draws from its own stream of that seed).
pub type BehaviourFactory = Arc<dyn Fn(&BehaviourParams, u64) -> Box<dyn Behaviour> + Send + Sync>;

/// The chapter's three behaviours (§7.6.1), in the order of its modulation `(k_o, k_a, k_p)`.
pub const CHAPTER_BEHAVIOURS: [&str; 3] = ["optomotor", "avoidance", "phonotaxis"];

/// The built-in behaviours, with what each does.
pub const BUILTIN_BEHAVIOURS: [(&str, &str); 5] = [
    (
        "optomotor",
        "Ao = −AF(t−1), compensate the previous turn (7.12)",
    ),
    (
        "avoidance",
        "Aa: potential field from the front, left, right readings (7.13)",
    ),
    (
        "phonotaxis",
        "Ap = clamp(g·phase), turn toward the target (7.14)",
    ),
    ("wander", "Aw = u·max_turn, u uniform in [−1, 1], seeded"),
    ("anti-phonotaxis", "−Ap, turn away from the target"),
];

fn builtin(name: &str, seed: u64) -> Option<Box<dyn Behaviour>> {
    Some(match name {
        "optomotor" => Box::new(Optomotor),
        "avoidance" => Box::new(Avoidance),
        "phonotaxis" => Box::new(Phonotaxis),
        "wander" => Box::new(Wander::new(seed)),
        "anti-phonotaxis" => Box::new(AntiPhonotaxis),
        _ => return None,
    })
}

fn user_registry() -> &'static RwLock<BTreeMap<String, BehaviourFactory>> {
    static REGISTRY: OnceLock<RwLock<BTreeMap<String, BehaviourFactory>>> = OnceLock::new();
    REGISTRY.get_or_init(Default::default)
}

/// Whether `name` can name a behaviour: 1 to 40 characters of ASCII letters, digits, `-` and
/// `_`, starting with a letter (so a comma-separated list and a series name are unambiguous).
fn check_name(name: &str) -> Result<()> {
    let ok = (1..=40).contains(&name.len())
        && name.starts_with(|c: char| c.is_ascii_alphabetic())
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidParam(format!(
            "behaviour name {name:?}: 1 to 40 ASCII letters, digits, '-' or '_', starting with a letter"
        )))
    }
}

/// Add a behaviour of the user's program under `name`, built by `factory` for every run whose
/// set names it (`experiment spark --behaviours …,name` in a program that registered it, or a
/// [`BehaviourSet`] in code). Registering a name again replaces its factory; a built-in's name
/// or a malformed one is refused. The built behaviour's [`Behaviour::name`] must be `name`.
pub fn register_behaviour<F>(name: &str, factory: F) -> Result<()>
where
    F: Fn(&BehaviourParams, u64) -> Box<dyn Behaviour> + Send + Sync + 'static,
{
    check_name(name)?;
    if builtin(name, 0).is_some() {
        return Err(Error::InvalidParam(format!(
            "behaviour {name:?} is built in and cannot be registered again"
        )));
    }
    let mut reg = user_registry().write().unwrap_or_else(|e| e.into_inner());
    reg.insert(name.to_string(), Arc::new(factory));
    Ok(())
}

/// Every behaviour name known now: the built-ins, then the registered ones.
pub fn known_behaviours() -> Vec<String> {
    let mut names: Vec<String> = BUILTIN_BEHAVIOURS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    let reg = user_registry().read().unwrap_or_else(|e| e.into_inner());
    names.extend(reg.keys().cloned());
    names
}

/// The behaviour called `name`, built for a run of `seed`.
pub fn behaviour_by_name(
    name: &str,
    params: &BehaviourParams,
    seed: u64,
) -> Result<Box<dyn Behaviour>> {
    if let Some(b) = builtin(name, seed) {
        return Ok(b);
    }
    let factory = {
        let reg = user_registry().read().unwrap_or_else(|e| e.into_inner());
        reg.get(name).cloned()
    };
    let Some(factory) = factory else {
        return Err(Error::InvalidParam(format!(
            "unknown behaviour {name:?} (known: {})",
            known_behaviours().join(", ")
        )));
    };
    let b = factory(params, seed);
    if b.name() != name {
        return Err(Error::InvalidParam(format!(
            "the behaviour registered as {name:?} calls itself {:?}",
            b.name()
        )));
    }
    Ok(b)
}

/// The names of the behaviours a controller modulates, in the order of its modulation's
/// weights: at least one, no name twice. Written `optomotor,avoidance,phonotaxis` on the
/// command line and as a list of names in a brain file. The default is the chapter's three
/// ([`CHAPTER_BEHAVIOURS`]).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "Vec<String>", into = "Vec<String>")]
pub struct BehaviourSet(Vec<String>);

impl Default for BehaviourSet {
    fn default() -> Self {
        Self::chapter()
    }
}

impl BehaviourSet {
    /// The chapter's three: optomotor, avoidance, phonotaxis.
    pub fn chapter() -> Self {
        Self(CHAPTER_BEHAVIOURS.iter().map(|s| s.to_string()).collect())
    }

    /// A set of these names: at least one, each well formed, none twice. Whether each is known
    /// is checked when the set is built ([`Self::build`]), since a program may register its
    /// own behaviours after reading a set.
    pub fn new<S: AsRef<str>>(names: &[S]) -> Result<Self> {
        if names.is_empty() {
            return Err(Error::InvalidParam(
                "a behaviour set needs at least one behaviour".into(),
            ));
        }
        let mut out: Vec<String> = Vec::with_capacity(names.len());
        for n in names {
            let n = n.as_ref();
            check_name(n)?;
            if out.iter().any(|o| o == n) {
                return Err(Error::InvalidParam(format!(
                    "behaviour {n:?} appears twice in the set"
                )));
            }
            out.push(n.to_string());
        }
        Ok(Self(out))
    }

    /// The set of a comma-separated list, `optomotor,avoidance,phonotaxis` (spaces around
    /// names are ignored).
    pub fn parse(list: &str) -> Result<Self> {
        let names: Vec<&str> = list.split(',').map(str::trim).collect();
        Self::new(&names)
    }

    /// The names, in order.
    pub fn names(&self) -> &[String] {
        &self.0
    }

    /// N, the number of behaviours (≥ 1).
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Never: a set has at least one behaviour.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Whether this is the chapter's set.
    pub fn is_chapter(&self) -> bool {
        self.0 == CHAPTER_BEHAVIOURS
    }

    /// Each behaviour built for a run of `seed`; an unknown name is an error listing the known
    /// ones.
    pub fn build(&self, params: &BehaviourParams, seed: u64) -> Result<Vec<Box<dyn Behaviour>>> {
        self.0
            .iter()
            .map(|n| behaviour_by_name(n, params, seed))
            .collect()
    }

    /// Every name known ([`known_behaviours`]), or the first unknown one as an error.
    pub fn check_known(&self) -> Result<()> {
        let known = known_behaviours();
        match self.0.iter().find(|n| !known.contains(n)) {
            None => Ok(()),
            Some(n) => Err(Error::InvalidParam(format!(
                "unknown behaviour {n:?} (known: {})",
                known.join(", ")
            ))),
        }
    }

    /// The names of the modulation's telemetry series, one per behaviour in order (the
    /// recording's `/controller/scalars` fields and the trace's columns): `k_o`, `k_a`, `k_p`
    /// for the chapter's three, `k_<name>` (with `-` written `_`) for any other. A Plot panel of
    /// the modulation shows these series.
    pub fn series(&self) -> Vec<String> {
        self.0.iter().map(|n| series_name(n)).collect()
    }

    /// [`BehaviourSet::series`] as static names (a controller's telemetry names are static;
    /// each distinct name is stored once for the program's life).
    pub fn static_series(&self) -> Vec<&'static str> {
        self.0.iter().map(|n| intern(&series_name(n))).collect()
    }
}

/// A command line's `--behaviours LIST`: a comma-separated set ([`BehaviourSet::parse`]), the
/// error as text (clap's value parser); whether each name is known is checked when the set is
/// built or its plan validated.
pub fn parse_behaviour_list(list: &str) -> std::result::Result<BehaviourSet, String> {
    BehaviourSet::parse(list).map_err(|e| e.to_string())
}

impl std::fmt::Display for BehaviourSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0.join(","))
    }
}

impl std::str::FromStr for BehaviourSet {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::parse(s)
    }
}

impl TryFrom<Vec<String>> for BehaviourSet {
    type Error = Error;
    fn try_from(v: Vec<String>) -> Result<Self> {
        Self::new(&v)
    }
}

impl From<BehaviourSet> for Vec<String> {
    fn from(s: BehaviourSet) -> Self {
        s.0
    }
}

/// The telemetry series of the weight of behaviour `name`: `k_o`, `k_a`, `k_p` for the
/// chapter's optomotor, avoidance and phonotaxis, else `k_` followed by the name with every
/// character other than a letter, digit or `_` written `_` (`anti-phonotaxis` →
/// `k_anti_phonotaxis`), a field name every viewer's message path accepts.
pub fn series_name(name: &str) -> String {
    match name {
        "optomotor" => "k_o".into(),
        "avoidance" => "k_a".into(),
        "phonotaxis" => "k_p".into(),
        _ => {
            let tail: String = name
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '_' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            format!("k_{tail}")
        }
    }
}

/// `name` as a `&'static str` (telemetry names are static): each distinct name is stored once
/// for the life of the program, so a program that builds many controllers of a set stores its
/// names once.
fn intern(name: &str) -> &'static str {
    static NAMES: OnceLock<Mutex<std::collections::BTreeSet<&'static str>>> = OnceLock::new();
    let mut names = NAMES
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(&n) = names.get(name) {
        return n;
    }
    let leaked: &'static str = Box::leak(name.to_string().into_boxed_str());
    names.insert(leaked);
    leaked
}
