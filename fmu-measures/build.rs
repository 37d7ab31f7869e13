//! Generates the variable tables of SuspensionMeasures from
//! modelDescription/SuspensionMeasures.xml, refusing to build when the XML is inconsistent.

fn main() {
    fmi2_description::codegen::build_script("../modelDescription/SuspensionMeasures.xml");
}
