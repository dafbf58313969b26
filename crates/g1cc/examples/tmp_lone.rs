use g1cc::mesh::Mesh;
use g1cc::patches::evaluation::{evaluate_points, CurvatureOutputs, CurvatureWriter, DerivativeWriter, NormalWriter};
use g1cc::patches::{BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let polygons = g1cc::mesh::io::read_polygons(std::path::Path::new(&args[1])).unwrap().polygons;
    let raw = std::fs::read(&args[2]).unwrap();
    let n = i64::from_le_bytes(raw[..8].try_into().unwrap()) as usize;
    let ids: Vec<i64> = (0..n).map(|i| i32::from_le_bytes(raw[8 + 4 * i..12 + 4 * i].try_into().unwrap()) as i64).collect();
    let f = |o: usize| -> Vec<f64> { (0..n).map(|i| f64::from_le_bytes(raw[o + 8 * i..o + 8 * i + 8].try_into().unwrap())).collect() };
    let (u, v) = (f(8 + 4 * n), f(8 + 12 * n));
    let surface = Surface::build(&Mesh::new(polygons).unwrap(), BuildOptions { scheme: Scheme::G1(Strategy::CS_S), prepare: false, ..Default::default() }).unwrap();
    let reps: usize = args[3].parse().unwrap();
    let q = std::env::var("Q").unwrap_or("p".into());
    let (mut a, mut b, mut c, mut d) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut e, mut g) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    let mut best = f64::MAX;
    for _ in 0..reps {
        let t = std::time::Instant::now();
        match q.as_str() {
            "curv" => {
                let w = CurvatureWriter::new(CurvatureOutputs { gauss: &mut a, mean: &mut b, k1: &mut c, k2: &mut d, direction1: &mut e, direction2: &mut g }, n).unwrap();
                evaluate_points(surface.patches(), &ids, &u, &v, &w).unwrap();
            }
            "normals" => evaluate_points(surface.patches(), &ids, &u, &v, &NormalWriter::new(&mut e, n).unwrap()).unwrap(),
            _ => evaluate_points(surface.patches(), &ids, &u, &v, &DerivativeWriter::<0>::new(vec![&mut e[..]], n).unwrap()).unwrap(),
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("{q} {:.1} ns/pt {}", best / n as f64 * 1e9, e[7][0] + a[7]);
}
