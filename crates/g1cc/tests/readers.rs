//! Readers and writers: OBJ, OFF and PLY syntax, error messages with lines, round trips, and
//! property tests that random or mutated input never panics.

use std::path::Path;

use g1cc::mesh::io::{build_mesh, parse_bytes, write_polygons, MeshFormat, ParsedMesh};
use g1cc::mesh::primitives::{cube, torus};
use g1cc::mesh::{MeshError, PolygonMesh};
use g1cc::patches::{BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
use proptest::prelude::*;

fn parse(text: &[u8], format: MeshFormat) -> Result<ParsedMesh, MeshError> {
    parse_bytes(text, format, Path::new("input"))
}

fn message(result: Result<impl std::fmt::Debug, MeshError>) -> String {
    result.expect_err("expected an error").to_string()
}

#[test]
fn obj_face_index_forms_comments_crlf_and_tags() {
    let text = b"# a quad and a triangle\r\nmtllib x.mtl\r\no thing\r\nv 0 0 0\r\nv 1 0 0\r\nv 1 1 0 # trailing\r\n\
v 0 1 0\r\nvt 0 0\r\nvn 0 0 1\r\ng group\r\ns 1\r\nusemtl m\r\nf 1/1/1 2/1/1 3//1 4/1\r\nf -4 -2 -1\r\n\
t crease 2/1/0 1 2 4.5\r\nt interpolateboundary 1/0/0 1\r\nt smoothtriangles 0/0/1 catmark\r\n";
    let parsed = parse(text, MeshFormat::Obj).unwrap();
    let p = &parsed.polygons;
    assert_eq!(p.vertex_count(), 4);
    assert_eq!(p.face(0), &[0, 1, 2, 3]);
    assert_eq!(p.face(1), &[0, 2, 3]);
    // Applied tags become features; the others stay tags, to be named by a build.
    assert_eq!(p.features.creases, vec![g1cc::mesh::Crease { vertices: [1, 2], sharpness: 4.5 }]);
    assert_eq!(p.features.boundary, Some(g1cc::mesh::BoundaryInterpolation::EdgeAndCorner));
    assert_eq!(p.tags.len(), 1);
    assert_eq!(p.tags[0].name, "smoothtriangles");
    assert_eq!(p.tags[0].strings, vec!["catmark".to_string()]);
    assert_eq!(parsed.face_lines.as_deref(), Some(&[13u32, 14][..]));
    assert_eq!(parsed.feature_lines.as_ref().map(|l| l.creases.clone()), Some(vec![15]));
}

#[test]
fn obj_errors_name_the_line() {
    assert_eq!(message(parse(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", MeshFormat::Obj)), "input:4: face index 0 is invalid (OBJ indices start at 1)");
    assert!(message(parse(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", MeshFormat::Obj)).starts_with("input:4: face index 9 is out of range"));
    assert!(message(parse(b"v 0 0 0\nv 1 x 0\n", MeshFormat::Obj)).starts_with("input:2: vertex coordinate 'x'"));
    assert!(message(parse(b"v 0 0 0\nbanana 3\n", MeshFormat::Obj)).starts_with("input:2: unknown OBJ statement 'banana'"));
    assert!(message(parse(b"v 0 0 0\nf 1 -3 1\n", MeshFormat::Obj)).starts_with("input:2: relative face index -3"));
    assert!(message(parse(b"v 0 0\n", MeshFormat::Obj)).starts_with("input:1: a vertex needs 3 coordinates"));
    assert!(message(parse(b"t crease 2/1/0 1 2\n", MeshFormat::Obj)).contains("announces 3 values but has 2"));
    assert_eq!(message(parse(b"# nothing\n", MeshFormat::Obj)), "input: the file has no vertices and no faces");
}

#[test]
fn topology_errors_are_located_in_the_file() {
    let text = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
    let parsed = parse(text, MeshFormat::Obj).unwrap();
    let error = build_mesh(parsed, Path::new("input"), false).unwrap_err();
    assert!(error.to_string().starts_with("input:6: non-manifold edge (0, 1)"), "{error}");
    let text = b"v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n";
    let error = build_mesh(parse(text, MeshFormat::Obj).unwrap(), Path::new("input"), false).unwrap_err();
    assert!(error.to_string().starts_with("input:3: vertex 2 has a non-finite coordinate"), "{error}");
}

#[test]
fn off_variants_and_errors() {
    let text = b"OFF\n# comment\n4 2 0\n0 0 0\n1 0 0 255 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3 1 1 1\n";
    let parsed = parse(text, MeshFormat::Off).unwrap();
    assert_eq!(parsed.polygons.face(1), &[0, 2, 3]);
    let inline = parse(b"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::Off).unwrap();
    assert_eq!(inline.polygons.face_count(), 1);
    assert!(message(parse(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", MeshFormat::Off)).starts_with("input:6: face index 3 is out of range"));
    assert!(message(parse(b"OFF\n3 1 0\n0 0 0\n1 0 0\n", MeshFormat::Off)).contains("ends after 2 of 3 vertices"));
    assert!(message(parse(b"PLY\n", MeshFormat::Off)).starts_with("input:1: expected the OFF header"));
}

fn ply_header(format: &str, extra: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment test\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
         property uchar red\nelement face 2\nproperty list uchar int vertex_indices\n{extra}end_header\n"
    )
}

#[test]
fn ply_ascii_and_binary_both_byte_orders() {
    let ascii = ply_header("ascii", "") + "0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n3 0 1 2\n3 0 2 3\n";
    let expected = parse(ascii.as_bytes(), MeshFormat::Ply).unwrap().polygons;
    assert_eq!(expected.positions[2], [1.0, 1.0, 0.0]);
    for big_endian in [false, true] {
        let mut data = ply_header(if big_endian { "binary_big_endian" } else { "binary_little_endian" }, "element extra 1\nproperty short q\n").into_bytes();
        for p in &expected.positions {
            for c in p {
                let x = *c as f32;
                data.extend_from_slice(&if big_endian { x.to_be_bytes() } else { x.to_le_bytes() });
            }
            data.push(7);
        }
        for face in expected.faces() {
            data.push(face.len() as u8);
            for &v in face {
                let i = v as i32;
                data.extend_from_slice(&if big_endian { i.to_be_bytes() } else { i.to_le_bytes() });
            }
        }
        data.extend_from_slice(&[0, 1]);
        let parsed = parse(&data, MeshFormat::Ply).unwrap();
        assert_eq!(parsed.polygons.positions, expected.positions);
        assert_eq!(parsed.polygons.face_vertices, expected.face_vertices);
        let truncated = &data[..data.len() - 5];
        assert!(message(parse(truncated, MeshFormat::Ply)).contains("binary data ends inside"));
    }
    assert!(message(parse((ply_header("ascii", "") + "0 0 0 1\n").as_bytes(), MeshFormat::Ply)).contains("ends before vertex 1"));
}

#[test]
fn writers_round_trip_exactly() {
    let mut polygons = torus(5, 4, 3.0, 1.0);
    polygons.positions[3][1] = 0.1 + 0.2; // not a short decimal
    let folder = tempfile::tempdir().unwrap();
    for name in ["m.obj", "m.off", "m.ply"] {
        let path = folder.path().join(name);
        write_polygons(&polygons, &path).unwrap();
        let back = g1cc::mesh::io::read_polygons(&path).unwrap().polygons;
        assert_eq!(back.positions, polygons.positions, "{name}");
        assert_eq!(back.face_vertices, polygons.face_vertices, "{name}");
        assert_eq!(back.face_offsets, polygons.face_offsets, "{name}");
    }
    assert_eq!(std::fs::read_dir(folder.path()).unwrap().count(), 3, "no temporary files left behind");
}

/// A valid mesh as OBJ text: the cube (eight extraordinary vertices, so the G1 build prepares
/// and builds biquintic patches) beside a 4×3 torus, a semi-sharp crease on the cube's edge
/// 0–2, a corner and a texture coordinate. Mutations of it start from a mesh that builds.
fn sample_obj() -> Vec<u8> {
    let mut polygons: PolygonMesh = cube();
    let ring = torus(4, 3, 2.0, 1.0);
    let offset = polygons.vertex_count() as u32;
    polygons.positions.extend(ring.positions.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    for f in 0..ring.face_count() {
        let face: Vec<u32> = ring.face(f).iter().map(|v| v + offset).collect();
        polygons.face_vertices.extend(&face);
        polygons.face_offsets.push(polygons.face_vertices.len() as u32);
    }
    let mut out = Vec::new();
    g1cc::mesh::io::obj::write(&polygons, &mut out).unwrap();
    out.extend_from_slice(b"t crease 2/1/0 0 2 3.0\nt corner 1/1/0 5 10\nvt 0 1\n");
    out
}

/// Everything a user does with a mesh that was read: statistics, limit, both surfaces,
/// evaluation. An error is fine; a panic fails the test, and so does a non-finite number
/// from finite input.
fn use_the_mesh(mesh: &g1cc::mesh::Mesh) {
    let _ = g1cc::mesh::statistics::statistics(mesh);
    let finite_input = mesh.positions().iter().flatten().all(|x| x.is_finite() && x.abs() < 1e100);
    if let Ok(limit) = g1cc::subdivision::limit_points(mesh, Default::default()) {
        assert!(!finite_input || limit.iter().flatten().all(|x| x.is_finite()));
    }
    for scheme in [Scheme::Acc3, Scheme::G1(Strategy::CS_S)] {
        if let Ok(surface) = Surface::build(mesh, BuildOptions { scheme, ..Default::default() }) {
            for patch in 0..surface.patches().patch_count() {
                let point = surface.patches().evaluate(patch, 0.3, 0.6, 1);
                assert!(!finite_input || point.p.iter().chain(&point.pu).all(|x| x.is_finite()), "patch {patch}");
            }
        }
    }
}

#[test]
fn the_mutation_base_builds_and_most_mutations_reach_the_surface() {
    let (mesh, _) = build_mesh(parse(&sample_obj(), MeshFormat::Obj).unwrap(), Path::new("input"), true).unwrap();
    assert_eq!(mesh.features().creases.len(), 1);
    use_the_mesh(&mesh);
    // Digit edits keep the syntax: a fixed sequence of them (a linear congruential generator)
    // must mostly give meshes that build, so that the property test below reaches that far.
    let base = sample_obj();
    let digits: Vec<usize> = (0..base.len()).filter(|&i| base[i].is_ascii_digit()).collect();
    let mut state = 12345u64;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) as usize
    };
    let mut built = 0;
    for _ in 0..200 {
        let mut data = base.clone();
        for _ in 0..3 {
            let i = digits[next() % digits.len()];
            data[i] = b'0' + (next() % 10) as u8;
        }
        if let Ok(parsed) = parse(&data, MeshFormat::Obj) {
            if let Ok((mesh, _)) = build_mesh(parsed, Path::new("input"), true) {
                use_the_mesh(&mesh);
                built += 1;
            }
        }
    }
    assert!(built >= 60, "only {built} of 200 digit mutations built a mesh");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600), header in 0usize..4) {
        let mut data = match header {
            0 => b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec(),
            1 => b"OFF\n".to_vec(),
            2 => b"v 0 0 0\n".to_vec(),
            _ => Vec::new(),
        };
        data.extend_from_slice(&bytes);
        for format in [MeshFormat::Obj, MeshFormat::Off, MeshFormat::Ply] {
            if let Ok(parsed) = parse(&data, format) {
                if let Ok((mesh, _)) = build_mesh(parsed, Path::new("input"), true) {
                    use_the_mesh(&mesh);
                }
            }
        }
    }

    #[test]
    fn mutated_obj_never_panics(edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..4), 1..12)) {
        let mut data = sample_obj();
        for (at, byte, kind) in edits {
            let i = at.index(data.len());
            match kind {
                0 => data[i] = byte,
                1 => { data.remove(i); }
                2 => data.insert(i, byte),
                _ => if data[i].is_ascii_digit() { data[i] = b'0' + byte % 10 },
            }
        }
        if let Ok(parsed) = parse(&data, MeshFormat::Obj) {
            if let Ok((mesh, _)) = build_mesh(parsed, Path::new("input"), true) {
                use_the_mesh(&mesh);
            }
        }
    }
}

#[test]
fn malformed_ply_and_off_files_name_the_line_and_the_problem() {
    let vertices = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
    let faces = "element face 1\nproperty list uchar int vertex_indices\n";
    let cases: Vec<(String, MeshFormat, &str)> = vec![
        (format!("ply\nformat binary_middle_endian 1.0\n{vertices}{faces}end_header\n"), MeshFormat::Ply, "input:2: unknown PLY format"),
        (format!("ply\nformat ascii 1.0\nelement vertex\n{faces}end_header\n"), MeshFormat::Ply, "input:3: an element line needs a name and a count"),
        (format!("ply\nformat ascii 1.0\nelement vertex -3\n{faces}end_header\n"), MeshFormat::Ply, "input:3: element count -3 is out of range"),
        (format!("ply\nformat ascii 1.0\n{vertices}element face 1\nproperty list uchar vertex_indices\nend_header\n"), MeshFormat::Ply,
         "input:8: a list property needs a count type, an item type and a name"),
        (format!("ply\nformat ascii 1.0\n{vertices}element face 1\nproperty list float int vertex_indices\nend_header\n"), MeshFormat::Ply,
         "input:8: a list count type must be an integer type"),
        (format!("ply\nformat ascii 1.0\nelement vertex 3\nproperty float\n{faces}end_header\n"), MeshFormat::Ply, "input:4: a property needs a type and a name"),
        (format!("ply\nformat ascii 1.0\n{vertices}{faces}obj_info x\nfrobnicate 3\nend_header\n"), MeshFormat::Ply, "input:10: unknown PLY header line 'frobnicate'"),
        (format!("ply\nformat ascii 1.0\n{vertices}end_header\n0 0 0\n1 0 0\n0 1 0\n"), MeshFormat::Ply, "a PLY mesh needs 'vertex' and 'face' elements"),
        (format!("ply\nformat ascii 1.0\n{vertices}{faces}end_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"), MeshFormat::Ply,
         "input:13: a face needs at least 3 vertices, found 2"),
        (format!("ply\nformat ascii 1.0\n{vertices}{faces}end_header\n0 0 0 7\n1 0 0\n0 1 0\n3 0 1 2\n"), MeshFormat::Ply,
         "input:10: unexpected value '7' at the end of the record"),
        (format!("ply\nformat ascii 1.0\n{vertices}{faces}end_header\n0 0\n"), MeshFormat::Ply, "input:10: vertex 0 has too few values"),
        ("OFF BINARY\n3 1 0\n".to_string(), MeshFormat::Off, "input:1: binary OFF is not supported"),
        ("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n".to_string(), MeshFormat::Off, "input:4: a vertex needs 3 coordinates, found 2"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n".to_string(), MeshFormat::Off, "input:6: a face needs at least 3 vertices, found 2"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n".to_string(), MeshFormat::Off, "input:6: the face announces 3 vertices but lists 2"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n0 1\n".to_string(), MeshFormat::Off, "input:7: unexpected data after the last face"),
        ("OFF\n3 1 2\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n0 1\n".to_string(), MeshFormat::Off,
         "the header announces 2 sharp edges but 1 records follow the faces"),
        ("OFF\n3 1 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n0 1 2\n".to_string(), MeshFormat::Off, "input:7: a sharp edge is two 0-based vertex ids 'v1 v2'"),
    ];
    for (text, format, expected) in cases {
        let got = message(parse(text.as_bytes(), format));
        assert!(got.contains(expected), "{text:?}\n  gave {got:?}\n  expected {expected:?}");
    }
}

#[test]
fn every_error_names_the_layer_it_comes_from() {
    use g1cc::export::{save_surface, SaveOptions};
    use g1cc::mesh::{ErrorFamily, Mesh};
    // Read: a file that is not there; Mesh: an edge of three faces, located at its line.
    let missing = g1cc::mesh::io::read_polygons(Path::new("/nonexistent/mesh.obj")).unwrap_err();
    assert_eq!(missing.family(), ErrorFamily::Read);
    let parsed = parse(b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n", MeshFormat::Obj).unwrap();
    let three_faces = build_mesh(parsed, Path::new("input"), false).unwrap_err();
    assert!(matches!(three_faces, MeshError::InFile { .. }), "{three_faces}");
    assert_eq!(three_faces.family(), ErrorFamily::Mesh);
    // Build: a precondition unprepared; Usage: a wrong count of positions; Export: a format
    // there is no writer for, named by the file.
    let triangle = PolygonMesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![0, 3], vec![0, 1, 2]).unwrap();
    let triangle = Mesh::new(triangle).unwrap();
    let unprepared = Surface::build(&triangle, BuildOptions { scheme: Scheme::Acc3, prepare: false, ..Default::default() }).unwrap_err();
    assert_eq!(unprepared.family(), ErrorFamily::Build, "{unprepared}");
    let mut surface = Surface::build(&Mesh::new(cube()).unwrap(), BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..Default::default() }).unwrap();
    let wrong_count = surface.update(&[[0.0; 3]; 3]).unwrap_err();
    assert_eq!(wrong_count.family(), ErrorFamily::Usage, "{wrong_count}");
    let options = SaveOptions { samples: 4, ..Default::default() };
    let unknown = save_surface(&surface, Path::new("surface.dwg"), &options).unwrap_err();
    assert_eq!(unknown.family(), ErrorFamily::Export);
    assert!(unknown.to_string().starts_with("surface.dwg: cannot save a surface as .dwg"), "{unknown}");
}
