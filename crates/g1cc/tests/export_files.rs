//! Export files that no package reader checks: BezierView round trip through our own reader.

use g1cc::mesh::primitives::cube;
use g1cc::mesh::Mesh;
use g1cc::patches::{BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy;

#[test]
fn bezierview_round_trip_is_exact() {
    let surface = Surface::build(&Mesh::new(cube()).unwrap(), BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..Default::default() }).unwrap();
    let folder = tempfile::tempdir().unwrap();
    let path = folder.path().join("cube.bv");
    g1cc::export::bezierview::write_bezierview(&surface, &path).unwrap();
    let back = g1cc::export::bezierview::read_bezierview(&path).unwrap();
    assert_eq!(&back, surface.patches());
    std::fs::write(&path, "5 3 3\n0 0 0\n").unwrap();
    let error = g1cc::export::bezierview::read_bezierview(&path).unwrap_err().to_string();
    assert!(error.contains(":1: the file ends inside a patch"), "{error}");
}
