//! The reproduction report's figures of its RD-CNN sections (`experiment::chapter`): Figs.
//! 7.3 and 7.7 (dispersion), Fig. 7.6 (corner subsets) and Fig. 7.8 (basins), each drawn from
//! its section's measurement into the report's folder; each returns the figures it wrote, for
//! the section.

use std::path::Path;

use crate::cnn::trials;
use crate::cnn::turing::Spectrum;
use crate::error::Result;
use crate::experiment::chapter::{Basins, Modes, Subsets};
use crate::experiment::report::Figure;

use super::{basin_map, dispersion, subset_bars, DispersionCurve, SubsetBars};

/// Figs. 7.3 and 7.7's file and alt text.
pub const DISPERSION_FIGURE: (&str, &str) = (
    "fig_7_3_7_7_dispersion.png",
    "Figs. 7.3 and 7.7: Re λ(k²) at γ = 5 and 20 with the grid's modes, unstable ones filled",
);

/// Fig. 7.6's file and alt text.
pub const SUBSETS_FIGURE: (&str, &str) = (
    "fig_7_6_subsets.png",
    "Fig. 7.6: the most frequent patterns of each corner subset",
);

/// Fig. 7.8's file and alt text.
pub const BASINS_FIGURE: (&str, &str) = (
    "fig_7_8_basins.png",
    "Fig. 7.8: basins of attraction of C(1,4) × C(4,1) at γ = 20",
);

fn figure((file, alt): (&str, &str)) -> Vec<Figure> {
    vec![Figure::new(file, alt)]
}

/// Figs. 7.3 and 7.7: the dispersion curves at each γ of `m`, with the chapter's spectrum.
pub fn modes(dir: &Path, m: &Modes) -> Result<Vec<Figure>> {
    let curves: Vec<DispersionCurve> = m
        .gammas
        .iter()
        .map(|g| DispersionCurve::of(&g.params, Spectrum::Chapter))
        .collect();
    dispersion(&dir.join(DISPERSION_FIGURE.0), &curves)?;
    Ok(figure(DISPERSION_FIGURE))
}

/// Fig. 7.6: each corner subset's most frequent patterns.
pub fn subsets(dir: &Path, s: &Subsets) -> Result<Vec<Figure>> {
    let panels: Vec<SubsetBars> = trials::SUBSETS
        .iter()
        .zip(&s.histograms)
        .enumerate()
        .map(|(k, ((corners, expected), h))| SubsetBars::of(k + 1, corners, *expected, &h.patterns))
        .collect();
    subset_bars(&dir.join(SUBSETS_FIGURE.0), &panels)?;
    Ok(figure(SUBSETS_FIGURE))
}

/// Fig. 7.8: the noise seed 1's basin map.
pub fn basins(dir: &Path, b: &Basins) -> Result<Vec<Figure>> {
    basin_map(
        &dir.join(BASINS_FIGURE.0),
        &b.map,
        &format!(
            "Basins of attraction (Fig. 7.8), γ = 20, {}×{} samples",
            b.budget.res, b.budget.res
        ),
    )?;
    Ok(figure(BASINS_FIGURE))
}
