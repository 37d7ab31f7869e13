//! Generates the variable tables of FuzzySmcController from
//! modelDescription/FuzzySmcController.xml, refusing to build when the XML is inconsistent.

fn main() {
    fmi2_description::codegen::build_script("../modelDescription/FuzzySmcController.xml");
}
