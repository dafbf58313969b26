//! OBJ files (with crease, corner and hole tags) through both surfaces, evaluation and every
//! writer. Inputs are kept small (at most 64 faces of at most 16 vertices; surfaces of more than
//! 256 patches, after the refinements creases ask for, are built and evaluated but not written)
//! so that an execution stays within a second under the sanitizer; size limits have their own
//! tests.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some(mesh) = common::read(data, g1cc::mesh::io::MeshFormat::Obj) else { return };
    let small = mesh.face_count() <= 64 && (0..mesh.face_count() as u32).all(|f| mesh.topology().face_size(f) <= 16);
    if small {
        common::build_evaluate_and_save(&mesh);
    }
});
