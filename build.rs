//! Validates every WGSL kernel with naga (wgpu's own front end) so that a bad shader
//! edit fails `cargo build` with a span, without a GPU. Each kernel is checked as
//! the executor compiles it: `shaders/common.wgsl` prepended.

use std::path::Path;

fn main() {
    let common_path = Path::new("shaders/common.wgsl");
    println!("cargo:rerun-if-changed={}", common_path.display());
    let common = std::fs::read_to_string(common_path).expect("shaders/common.wgsl");
    for kernel in ["reynolds", "mesh_contact", "film2d"] {
        let path = format!("shaders/{kernel}.wgsl");
        println!("cargo:rerun-if-changed={path}");
        let body = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let source = format!("{common}{body}");
        let module = match naga::front::wgsl::parse_str(&source) {
            Ok(m) => m,
            Err(e) => panic!(
                "{path} (after common.wgsl): WGSL parse error\n{}",
                e.emit_to_string(&source)
            ),
        };
        let mut validator =
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty());
        if let Err(e) = validator.validate(&module) {
            panic!(
                "{path} (after common.wgsl): WGSL validation error\n{}",
                e.emit_to_string(&source)
            );
        }
    }
}
