//! README's results block is what `cargo run --release -- reproduce` (README's first command,
//! with its default settings) computes: the test runs it and compares the block between
//! `<!-- results:begin -->` and `<!-- results:end -->` with the `README-results.md` it writes.
//! `SPARK_ROVER_BLESS=1 cargo test --release --test readme_results` rewrites README's block.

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
    if std::env::var_os("SPARK_ROVER_BLESS").is_some() {
        let updated = format!("{}{fresh}{}", &readme[..start], &readme[end..]);
        std::fs::write(&path, updated).unwrap();
        eprintln!("wrote README.md's results block");
        return;
    }
    assert_eq!(
        shown, fresh,
        "README's results block differs from a fresh `reproduce`; if intended: \
         SPARK_ROVER_BLESS=1 cargo test --release --test readme_results"
    );
}
