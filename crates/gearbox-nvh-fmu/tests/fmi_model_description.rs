//! The checked-in modelDescription/GearboxNVH.xml is exactly what the code generates for the
//! default model (set GNVH_UPDATE_MODEL_DESCRIPTION=1 to rewrite it after an interface change).

use gearbox_nvh::model::Model;
use gearbox_nvh_fmu::model_description;

#[test]
fn checked_in_model_description_matches_the_code() {
    let generated = model_description(&Model::benchmark());
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .join("modelDescription/GearboxNVH.xml");
    if std::env::var_os("GNVH_UPDATE_MODEL_DESCRIPTION").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let checked_in = std::fs::read_to_string(&path).unwrap();
    assert!(
        checked_in == generated,
        "modelDescription/GearboxNVH.xml differs from the generated description; rerun with GNVH_UPDATE_MODEL_DESCRIPTION=1 and review the diff"
    );
}

#[test]
fn model_description_declares_what_the_standard_requires() {
    let xml = model_description(&Model::benchmark());
    for needle in [
        "fmiVersion=\"2.0\"",
        "modelIdentifier=\"GearboxNVH\"",
        "canNotUseMemoryManagementFunctions=\"true\"",
        "canHandleVariableCommunicationStepSize=\"true\"",
        "canGetAndSetFMUstate=\"true\"",
        "canSerializeFMUstate=\"true\"",
        "canInterpolateInputs=\"true\"",
        "maxOutputDerivativeOrder=\"1\"",
        "<DefaultExperiment",
        "<LogCategories>",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "name=\"op_speed\"",
        "name=\"hsg_panel_u\"",
    ] {
        assert!(xml.contains(needle), "missing {needle}");
    }
    // every variable has a description; Outputs and InitialUnknowns list exactly the outputs
    let n_vars = xml.matches("<ScalarVariable").count();
    assert_eq!(xml.matches("<ScalarVariable name=").count(), n_vars);
    assert!(!xml.contains("description=\"\""));
    let n_out = xml.matches("causality=\"output\"").count();
    let ms = &xml[xml.find("<ModelStructure>").unwrap()..];
    let outputs = &ms[..ms.find("</Outputs>").unwrap()];
    let initial = &ms[ms.find("<InitialUnknowns>").unwrap()..];
    assert_eq!(outputs.matches("<Unknown").count(), n_out);
    assert_eq!(initial.matches("<Unknown").count(), n_out);
    assert!(!xml.contains("generationDateAndTime"));
}
