//! Generates the variable tables of QuarterCarPlant from modelDescription/QuarterCarPlant.xml,
//! refusing to build when the XML is inconsistent.

fn main() {
    fmi2_description::codegen::build_script("../modelDescription/QuarterCarPlant.xml");
}
