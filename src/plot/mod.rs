//! Figures, drawn with plotters to PNG or SVG (chosen by the file's extension), with a font
//! shipped in `assets/` so a figure looks the same on every machine.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;

use crate::error::{Error, Result};

static FONT: Once = Once::new();

/// The font family name used by every figure.
pub const FONT_FAMILY: &str = "sans-serif";

fn register_font() {
    FONT.call_once(|| {
        // The bytes are this crate's own asset; a failure here is a build defect.
        plotters::style::register_font(
            FONT_FAMILY,
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        )
        .map_err(|_| ())
        .expect("the shipped DejaVuSans.ttf is a valid font");
    });
}

/// An axis tick as a reader writes it: "100", not plotters' "100.0"; "0.25", not "0.250000"
/// (at most six decimals, trailing zeros dropped).
pub fn tick<T: Copy + Into<f64>>(v: &T) -> String {
    let v: f64 = (*v).into();
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// The kind of figure file, from the path's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
}

/// Check that `path` names a PNG or SVG file that can be written, before any work starts.
pub fn check_output(path: &Path) -> Result<Format> {
    let format = match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => Format::Png,
        Some("svg") => Format::Svg,
        _ => {
            return Err(Error::Unwritable {
                path: path.to_path_buf(),
                reason: "a figure must end in .png or .svg".into(),
            })
        }
    };
    let unwritable = |reason: String| Error::Unwritable {
        path: path.to_path_buf(),
        reason,
    };
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !parent.is_dir() {
        return Err(unwritable(format!(
            "folder {} does not exist",
            parent.display()
        )));
    }
    if path.is_dir() {
        return Err(unwritable("it is a folder".into()));
    }
    // Prove the folder is writable without touching an existing file of that name.
    let probe = parent.join(format!(".spark-rover-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| unwritable(e.to_string()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(format)
}

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Plot(e.to_string())
}

/// The chart's series legend in its upper-left corner (the SPARK test curve and the robustness
/// figure).
fn legend_upper_left<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>) -> Result<()>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT_FAMILY, 13))
        .draw()
        .map_err(plot_err)
}

/// A distinct colour for the pattern of rank `rank` (0 = most frequent).
pub fn pattern_colour(rank: usize) -> RGBColor {
    const FIRST: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    if rank < FIRST.len() {
        return FIRST[rank];
    }
    // Golden-angle hues for the rest.
    let hue = (rank as f64 * 0.618_033_988_75).fract();
    let (r, g, b) = hsl_to_rgb(hue, 0.55, 0.6);
    RGBColor(r, g, b)
}

fn hsl_to_rgb(h: f64, s: f64, l: f64) -> (u8, u8, u8) {
    let hsl = HSLColor(h, s, l);
    let c = hsl.to_backend_color().rgb;
    (c.0, c.1, c.2)
}

macro_rules! on_backend {
    ($path:expr, $size:expr, |$root:ident| $body:block) => {{
        register_font();
        let format = check_output($path)?;
        // Drawn into a unique temporary file with the same extension, renamed when complete
        // (crate::output): a failed draw or a full disk leaves no half figure.
        let tmp = crate::output::temp_file_keeping_extension($path)?.into_temp_path();
        let tmp_path: &Path = &tmp;
        match format {
            Format::Png => {
                let $root = BitMapBackend::new(tmp_path, $size).into_drawing_area();
                $body
                $root.present().map_err(plot_err)?;
            }
            Format::Svg => {
                let $root = SVGBackend::new(tmp_path, $size).into_drawing_area();
                $body
                $root.present().map_err(plot_err)?;
            }
        }
        // Never replaces a file: the commands draw into a staging folder
        // (crate::output::Staged) whose commit applies --force.
        crate::output::persist(tmp, $path, false)
    }};
}

/// An obstacle's closed outline in plot coordinates, as every arena figure draws it.
fn obstacle_outline(shape: &crate::sim::ObstacleShape) -> Vec<(f64, f64)> {
    shape
        .outline_px(48)
        .into_iter()
        .map(|(x, y)| (f64::from(x), f64::from(y)))
        .collect()
}

pub mod behaviours;
pub mod chapter;
mod marks;
pub mod repr;
pub mod robustness;
pub mod spark;
mod turing;

pub(crate) use marks::{centred_above, interval_bar, legend_strip, Mark};

pub use repr::{actions_map, new_patterns_per_interval, sensing_neurons, trajectory};
pub use turing::{
    basin_map, basin_map_labelled, dispersion, subset_bars, DispersionCurve, SubsetBars,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::MeanCi;

    /// Draw two intervals on a 0..100 axis: one inside it, one (`upper`) reaching past it.
    fn two_intervals(path: &Path, upper: f64) -> Result<()> {
        on_backend!(path, (300, 300), |root| {
            root.fill(&WHITE).map_err(plot_err)?;
            let mut chart = ChartBuilder::on(&root)
                .margin(20)
                .build_cartesian_2d(0.0f64..3.0, 0.0f64..100.0)
                .map_err(plot_err)?;
            let inside = MeanCi {
                mean: 40.0,
                ci95: 10.0,
                n: 3,
            };
            let past = MeanCi {
                mean: 60.0,
                ci95: upper - 60.0,
                n: 3,
            };
            interval_bar(&mut chart, 1.0, inside, 100.0, BLUE, 6)?;
            interval_bar(&mut chart, 2.0, past, 100.0, RED, 6)?;
        })
    }

    #[test]
    fn an_interval_cut_at_the_top_is_marked() {
        let dir = tempfile::tempdir().unwrap();
        let (inside, cut, cut_further) = (
            dir.path().join("inside.png"),
            dir.path().join("cut.png"),
            dir.path().join("cut_further.png"),
        );
        two_intervals(&inside, 95.0).unwrap();
        two_intervals(&cut, 250.0).unwrap();
        two_intervals(&cut_further, 400.0).unwrap();
        let read = |p: &Path| std::fs::read(p).unwrap();
        // A cut interval is drawn otherwise than one inside the axis, and its mark says its
        // upper end (250 against 400: the same bar up to the top, another number).
        assert_ne!(read(&inside), read(&cut));
        assert_ne!(read(&cut), read(&cut_further));
    }

    #[test]
    fn ticks_print_integers_without_a_decimal_point() {
        assert_eq!(tick(&100.0f64), "100");
        assert_eq!(tick(&1000.0f64), "1000");
        assert_eq!(tick(&0.0f64), "0");
        assert_eq!(tick(&-0.0f64), "0");
        assert_eq!(tick(&0.25f64), "0.25");
        assert_eq!(tick(&-0.5f64), "-0.5");
        assert_eq!(tick(&300.0f32), "300");
        assert_eq!(tick(&2.47f32), "2.47");
    }
}
