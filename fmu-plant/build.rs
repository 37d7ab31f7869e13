//! Generates the variable tables of QuarterCarPlant from modelDescription/QuarterCarPlant.xml,
//! refusing to build when the XML is inconsistent.

fn main() {
    let xml_path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription/QuarterCarPlant.xml");
    println!("cargo:rerun-if-changed={}", xml_path.display());
    let xml = std::fs::read_to_string(&xml_path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", xml_path.display()));
    let code = fmi2_description::codegen::generate(&xml)
        .unwrap_or_else(|e| panic!("{}:\n{e}", xml_path.display()));
    let out = std::path::Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"))
        .join("model_description.rs");
    std::fs::write(&out, code).unwrap_or_else(|e| panic!("cannot write {}: {e}", out.display()));
}
