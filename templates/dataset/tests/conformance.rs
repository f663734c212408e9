//! The dataset conformance suite, in-process through this crate's rlib.
//! (`eventlab test-plugin <name>` runs the same suite through the built cdylib.)

#[test]
fn conformance() {
    eventlab_plugin_testkit::dataset::assert_conforms(
        eventlab_dataset_template::eventlab_root_module,
    );
}
