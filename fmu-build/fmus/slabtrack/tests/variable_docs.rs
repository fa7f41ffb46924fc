//! docs/fmi.md's variable tables of the SlabTrack FMUs are the ones their variable table
//! generates: the test fails when the page is edited by hand or a variable changes without the
//! page being regenerated (`target/release/slabtrack fmu docs`).

use slabtrack_fmi_export::description::{doc_block, doc_block_markers};
use slabtrack_fmu::{Variant, variables};

#[test]
fn the_tables_of_docs_fmi_md_are_generated_from_the_variable_table() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../..")
        .join("docs/fmi.md");
    let page = std::fs::read_to_string(&path).expect("docs/fmi.md");
    for variant in Variant::ALL {
        let name = variant.model_name();
        let committed = doc_block(&page, name).unwrap_or_else(|| {
            panic!(
                "docs/fmi.md has no table of {name} (the line `{}`)",
                doc_block_markers(name).0.trim()
            )
        });
        assert!(
            committed == variables::markdown(variant),
            "docs/fmi.md's table of {name} differs from its variable table: regenerate it with \
             `target/release/slabtrack fmu docs`"
        );
    }
}
