//! README's results block is what `cargo run --release -- reproduce` (README's first command,
//! with its default settings) computes: the test runs it and compares the block between
//! `<!-- results:begin -->` and `<!-- results:end -->` with the `README-results.md` it writes.
//! The figures README shows (`assets/figures/`) are that run's figures, byte for byte.
//! `SPARK_ROVER_BLESS=1 cargo test --release --test readme_results` rewrites README's block
//! and copies the fresh figures into `assets/figures/`: the one command that regenerates them.

mod common;
use common::bin;

const BEGIN: &str = "<!-- results:begin -->\n";
const END: &str = "<!-- results:end -->";

#[test]
fn readme_results_are_what_reproduce_computes() {
    let dir = tempfile::tempdir().unwrap();
    common::succeed(bin().args(["reproduce", "--out"]).arg(dir.path()));
    let fresh = std::fs::read_to_string(
        dir.path()
            .join(spark_rover::experiment::report::README_RESULTS_FILE),
    )
    .unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let start = readme
        .find(BEGIN)
        .expect("README has no results:begin marker")
        + BEGIN.len();
    let end = readme.find(END).expect("README has no results:end marker");
    let shown = &readme[start..end];
    let figures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/figures");
    let shipped: Vec<std::path::PathBuf> = std::fs::read_dir(&figures)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    assert!(!shipped.is_empty(), "assets/figures has no PNG");
    if std::env::var_os("SPARK_ROVER_BLESS").is_some() {
        let updated = format!("{}{fresh}{}", &readme[..start], &readme[end..]);
        std::fs::write(&path, updated).unwrap();
        for p in &shipped {
            std::fs::copy(dir.path().join(p.file_name().unwrap()), p).unwrap();
        }
        eprintln!(
            "wrote README.md's results block and {} figures",
            shipped.len()
        );
        return;
    }
    for p in &shipped {
        let name = p.file_name().unwrap();
        // Every figure README shows is one `reproduce` draws.
        assert!(
            readme.contains(&format!("assets/figures/{}", name.to_string_lossy())),
            "assets/figures/{name:?} is not shown in README"
        );
        let fresh_png = std::fs::read(dir.path().join(name))
            .unwrap_or_else(|e| panic!("reproduce drew no {name:?}: {e}"));
        assert!(
            std::fs::read(p).unwrap() == fresh_png,
            "assets/figures/{name:?} is not what `reproduce` draws; if intended: \
             SPARK_ROVER_BLESS=1 cargo test --release --test readme_results"
        );
    }
    assert_eq!(
        shown, fresh,
        "README's results block differs from a fresh `reproduce`; if intended: \
         SPARK_ROVER_BLESS=1 cargo test --release --test readme_results"
    );
}
