//! The viewer layouts for the recordings and the live stream, one per viewer from one
//! definition: the same panels, topics, plot series and split, in the panel types and config
//! keys each viewer reads.
//!
//! - Foxglove (Studio 1.48 and the current 2.x): the pattern panel is the legacy Image panel
//!   (`ImageViewPanel`, config `cameraTopic`), which 1.48 draws and 2.x turns into its Image
//!   panel on import; titles in `foxglovePanelTitle`.
//! - Lichtblick: it knows no `ImageViewPanel` (its layout loader does not run the legacy Image
//!   panel's migration), so its pattern panel is its Image panel (`Image`, config
//!   `imageMode.imageTopic`); titles in `lichtblickPanelTitle`.
//!
//! The modulation plot has one series per behaviour ([`LayoutSpec::behaviours`]); the
//! chapter's three by default. The JSON is printed by a small printer of its own so that the
//! Foxglove layout is byte for byte the file shipped as `assets/foxglove-layout.json`.

use std::fmt::Write as _;

use super::schema::topics;

/// A viewer a layout is made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Viewer {
    /// Foxglove Studio 1.x and the current Foxglove (2.x).
    Foxglove,
    /// Lichtblick, the open-source successor of Foxglove Studio.
    Lichtblick,
}

impl Viewer {
    /// Every viewer, in the order the docs list them.
    pub const ALL: [Viewer; 2] = [Viewer::Foxglove, Viewer::Lichtblick];

    /// The name on the command line (`--viewer`).
    pub fn as_str(self) -> &'static str {
        match self {
            Viewer::Foxglove => "foxglove",
            Viewer::Lichtblick => "lichtblick",
        }
    }

    /// The file name `reproduce` gives this viewer's layout.
    pub fn file_name(self) -> &'static str {
        match self {
            Viewer::Foxglove => "foxglove-layout.json",
            Viewer::Lichtblick => "lichtblick-layout.json",
        }
    }

    /// The config key the viewer reads a panel's custom title from.
    fn title_key(self) -> &'static str {
        match self {
            Viewer::Foxglove => "foxglovePanelTitle",
            Viewer::Lichtblick => "lichtblickPanelTitle",
        }
    }
}

/// What the layouts are made from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LayoutSpec {
    /// The behaviours whose modulation weights the modulation plot draws, one series each
    /// (their `/controller/scalars` fields: [`crate::behaviour::series_name`]).
    pub behaviours: Vec<String>,
}

impl Default for LayoutSpec {
    /// The chapter's layout: the three behaviours.
    fn default() -> Self {
        Self::with_behaviours(crate::behaviour::CHAPTER_BEHAVIOURS)
    }
}

impl LayoutSpec {
    /// A layout whose modulation plot draws these behaviours.
    pub fn with_behaviours<S: Into<String>>(names: impl IntoIterator<Item = S>) -> Self {
        Self {
            behaviours: names.into_iter().map(Into::into).collect(),
        }
    }

    /// The layout of a run that modulates `set`.
    pub fn for_set(set: &crate::behaviour::BehaviourSet) -> Self {
        Self::with_behaviours(set.names().iter().cloned())
    }

    /// The layout for `viewer`, as the JSON text to import.
    pub fn json(&self, viewer: Viewer) -> String {
        let mut out = String::new();
        write_json(&mut out, &self.tree(viewer), 0);
        out.push('\n');
        out
    }

    /// The pattern panel's id: the legacy Image panel for Foxglove, the Image panel for
    /// Lichtblick.
    pub fn pattern_panel(viewer: Viewer) -> &'static str {
        match viewer {
            Viewer::Foxglove => "ImageViewPanel!pattern",
            Viewer::Lichtblick => "Image!pattern",
        }
    }

    fn tree(&self, viewer: Viewer) -> J {
        let title = |t: &str| (viewer.title_key().to_string(), s(t));
        let arena = block([
            title(
                "Arena (top-down, north up; units: px) and, right of it, the Turing pattern \
                 (black -1, white +1)",
            ),
            ("followTf".into(), s("world")),
            ("followMode".into(), s("follow-pose")),
            (
                "cameraState".into(),
                block([
                    ("perspective".into(), J::Bool(false)),
                    ("distance".into(), n(700.0)),
                    ("phi".into(), n(0.0)),
                    ("thetaOffset".into(), n(0.0)),
                    ("target".into(), nums(&[0.0, 0.0, 0.0])),
                    ("targetOffset".into(), nums(&[220.0, 150.0, 0.0])),
                    ("targetOrientation".into(), nums(&[0.0, 0.0, 0.0, 1.0])),
                    ("fovy".into(), n(45.0)),
                    ("near".into(), n(0.5)),
                    ("far".into(), n(5000.0)),
                ]),
            ),
            (
                "scene".into(),
                block([
                    ("enableStats".into(), J::Bool(false)),
                    ("backgroundColor".into(), s("#ffffff")),
                    (
                        "transforms".into(),
                        inline([
                            ("showLabel".into(), J::Bool(false)),
                            ("axisScale".into(), n(20.0)),
                        ]),
                    ),
                ]),
            ),
            (
                "transforms".into(),
                block([
                    ("frame:world".into(), visible(false)),
                    ("frame:rover".into(), visible(false)),
                ]),
            ),
            (
                "topics".into(),
                block(
                    [
                        topics::ARENA,
                        topics::ROVER,
                        topics::TRAJECTORY,
                        topics::RAYS,
                        topics::GRID,
                    ]
                    .map(|t| (t.to_string(), visible(true))),
                ),
            ),
            ("layers".into(), block([])),
        ]);
        let pattern_title = "Turing pattern (first layer, y1: black -1, white +1; spark and \
                             representation only; basic, random and random-motor have none)";
        let pattern = match viewer {
            Viewer::Foxglove => block([
                title(pattern_title),
                ("cameraTopic".into(), s(topics::PATTERN)),
                ("enabledMarkerTopics".into(), J::Arr(vec![])),
                ("mode".into(), s("fit")),
                ("smooth".into(), J::Bool(false)),
                ("synchronize".into(), J::Bool(false)),
                ("transformMarkers".into(), J::Bool(false)),
                ("zoom".into(), n(1.0)),
            ]),
            Viewer::Lichtblick => block([
                title(pattern_title),
                (
                    "imageMode".into(),
                    inline([("imageTopic".into(), s(topics::PATTERN))]),
                ),
            ]),
        };
        let series = |field: &str, label: &str| {
            inline([
                ("value".into(), s(&format!("{}.{field}", topics::SCALARS))),
                ("enabled".into(), J::Bool(true)),
                ("timestampMethod".into(), s("receiveTime")),
                ("label".into(), s(label)),
            ])
        };
        let plot = |t: &str, paths: Vec<J>| {
            block([
                title(t),
                ("paths".into(), J::Arr(paths)),
                ("showXAxisLabels".into(), J::Bool(true)),
                ("showYAxisLabels".into(), J::Bool(true)),
                ("showLegend".into(), J::Bool(true)),
                ("legendDisplay".into(), s("floating")),
                ("isSynced".into(), J::Bool(true)),
                ("xAxisVal".into(), s("timestamp")),
            ])
        };
        let reward = plot(
            "Reward RF and its change DRF (for basic and random: SPARK's reward, computed by \
             the recorder)",
            vec![series("rf", "RF"), series("drf", "DRF")],
        );
        let fields: Vec<String> = self
            .behaviours
            .iter()
            .map(|b| crate::behaviour::series_name(b))
            .collect();
        let modulation = plot(
            &format!(
                "Behaviour modulation {} (spark, basic 1/{} each, random its draw; \
                 representation and random-motor have none)",
                fields.join(", "),
                self.behaviours.len()
            ),
            self.behaviours
                .iter()
                .zip(&fields)
                .map(|(b, f)| series(f, &format!("{f} ({b})")))
                .collect(),
        );
        let events = block([
            title("Events"),
            ("topicToRender".into(), s(topics::EVENTS)),
            ("searchTerms".into(), J::Arr(vec![])),
            ("minLogLevel".into(), n(1.0)),
        ]);
        let split = |direction: &str, first: J, second: J, percent: f64| {
            block([
                ("direction".into(), s(direction)),
                ("first".into(), first),
                ("second".into(), second),
                ("splitPercentage".into(), n(percent)),
            ])
        };
        let pattern_id = Self::pattern_panel(viewer);
        let mosaic = split(
            "row",
            s("3D!arena"),
            split(
                "column",
                split("row", s(pattern_id), s("RosOut!events"), 45.0),
                split("column", s("Plot!reward"), s("Plot!modulation"), 50.0),
                40.0,
            ),
            60.0,
        );
        block([
            (
                "configById".into(),
                block([
                    ("3D!arena".into(), arena),
                    (pattern_id.into(), pattern),
                    ("Plot!reward".into(), reward),
                    ("Plot!modulation".into(), modulation),
                    ("RosOut!events".into(), events),
                ]),
            ),
            ("globalVariables".into(), block([])),
            ("userNodes".into(), block([])),
            ("playbackConfig".into(), inline([("speed".into(), n(1.0))])),
            ("layout".into(), mosaic),
        ])
    }
}

/// A JSON value, with the choice of printing an object on one line or one entry per line.
#[derive(Debug, Clone)]
enum J {
    Str(String),
    Num(f64),
    Bool(bool),
    /// On one line if every element is a number, string or boolean; else one per line.
    Arr(Vec<J>),
    /// One entry per line.
    Block(Vec<(String, J)>),
    /// On one line.
    Inline(Vec<(String, J)>),
}

impl J {
    fn is_scalar(&self) -> bool {
        matches!(self, J::Str(_) | J::Num(_) | J::Bool(_))
    }
}

fn s(text: &str) -> J {
    J::Str(text.to_string())
}

fn n(x: f64) -> J {
    J::Num(x)
}

fn nums(xs: &[f64]) -> J {
    J::Arr(xs.iter().map(|&x| n(x)).collect())
}

fn block<const N: usize>(entries: [(String, J); N]) -> J {
    J::Block(entries.into())
}

fn inline<const N: usize>(entries: [(String, J); N]) -> J {
    J::Inline(entries.into())
}

/// A topic or frame of the 3D panel, shown or hidden.
fn visible(shown: bool) -> J {
    inline([("visible".into(), J::Bool(shown))])
}

fn write_str(out: &mut String, text: &str) {
    out.push_str(&serde_json::to_string(text).unwrap_or_else(|_| "\"\"".to_string()));
}

fn write_json(out: &mut String, v: &J, indent: usize) {
    let pad = |out: &mut String, n: usize| out.push_str(&" ".repeat(n));
    match v {
        J::Str(t) => write_str(out, t),
        J::Num(x) => {
            let _ = write!(out, "{x}");
        }
        J::Bool(b) => {
            let _ = write!(out, "{b}");
        }
        J::Arr(items) if items.is_empty() => out.push_str("[]"),
        J::Arr(items) if items.iter().all(J::is_scalar) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_json(out, item, indent);
            }
            out.push(']');
        }
        J::Arr(items) => {
            out.push_str("[\n");
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(",\n");
                }
                pad(out, indent + 2);
                write_json(out, item, indent + 2);
            }
            out.push('\n');
            pad(out, indent);
            out.push(']');
        }
        J::Block(entries) | J::Inline(entries) if entries.is_empty() => out.push_str("{}"),
        J::Inline(entries) => {
            out.push_str("{ ");
            for (i, (k, item)) in entries.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_str(out, k);
                out.push_str(": ");
                write_json(out, item, indent);
            }
            out.push_str(" }");
        }
        J::Block(entries) => {
            out.push_str("{\n");
            for (i, (k, item)) in entries.iter().enumerate() {
                if i > 0 {
                    out.push_str(",\n");
                }
                pad(out, indent + 2);
                write_str(out, k);
                out.push_str(": ");
                write_json(out, item, indent + 2);
            }
            out.push('\n');
            pad(out, indent);
            out.push('}');
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_foxglove_layout_is_the_shipped_file() {
        assert_eq!(
            LayoutSpec::default().json(Viewer::Foxglove),
            include_str!("../../assets/foxglove-layout.json")
        );
    }

    #[test]
    fn each_layout_is_json_with_the_viewers_keys() {
        for viewer in Viewer::ALL {
            let text = LayoutSpec::default().json(viewer);
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            let configs = v["configById"].as_object().unwrap();
            let pattern = &configs[LayoutSpec::pattern_panel(viewer)];
            for (id, config) in configs {
                assert!(config[viewer.title_key()].is_string(), "{id} has no title");
            }
            match viewer {
                Viewer::Foxglove => assert_eq!(pattern["cameraTopic"], topics::PATTERN),
                Viewer::Lichtblick => {
                    assert_eq!(pattern["imageMode"]["imageTopic"], topics::PATTERN);
                    assert!(!text.contains("ImageViewPanel") && !text.contains("foxglove"));
                }
            }
        }
    }

    #[test]
    fn the_modulation_plot_has_a_series_per_behaviour() {
        let set = crate::behaviour::BehaviourSet::parse(
            "optomotor,avoidance,phonotaxis,wander,anti-phonotaxis",
        )
        .unwrap();
        let spec = LayoutSpec::for_set(&set);
        let v: serde_json::Value = serde_json::from_str(&spec.json(Viewer::Lichtblick)).unwrap();
        let plot = &v["configById"]["Plot!modulation"];
        let values: Vec<_> = plot["paths"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["value"].as_str().unwrap().to_string())
            .collect();
        assert_eq!(
            values,
            ["k_o", "k_a", "k_p", "k_wander", "k_anti_phonotaxis"]
                .map(|f| format!("{}.{f}", topics::SCALARS))
        );
        let title = plot["lichtblickPanelTitle"].as_str().unwrap();
        assert!(
            title.contains("k_o, k_a, k_p, k_wander, k_anti_phonotaxis") && title.contains("1/5"),
            "{title}"
        );
    }
}
