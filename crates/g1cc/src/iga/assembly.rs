//! Operators assembled over a surface's basis, and functions evaluated from their coefficients.
//!
//! Every result is the same to the last bit for any number of threads: each patch's (or
//! point's) part is computed alone, in parallel, and the parts are summed in patch (or point)
//! order on one thread.

use rayon::prelude::*;

use super::functions::{Jet, PatchFunctions, TangentFrame};
use super::quadrature::gauss_legendre;
use super::{IgaError, IgaResult};
use crate::patches::bezier::PatchBasis;
use crate::patches::Surface;

/// The bilinear forms [`assemble`] can integrate, over the surface Γ.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operator {
    /// `∫ φ_i φ_j`.
    Mass,
    /// `∫ ∇_Γφ_i · ∇_Γφ_j` (Laplace–Beltrami).
    Stiffness,
    /// `∫ Δ_Γφ_i Δ_Γφ_j`.
    Bilaplacian,
}

impl Operator {
    /// The names `from_name` accepts, in the order of `ALL`.
    pub const NAMES: [&'static str; 3] = ["mass", "stiffness", "bilaplacian"];
    /// Every operator.
    pub const ALL: [Operator; 3] = [Operator::Mass, Operator::Stiffness, Operator::Bilaplacian];

    /// The operator's name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
    /// The operator of a name in `NAMES`.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::NAMES.iter().position(|&n| n == name).map(|k| Self::ALL[k]).ok_or_else(|| {
            format!("unknown operator {name:?} (expected one of {})", Self::NAMES.join(", "))
        })
    }
}

/// Square sparse matrices over the basis sharing one pattern: compressed rows, columns sorted
/// within each row, one value array per operator asked for (in the order asked).
#[derive(Clone, Debug, PartialEq)]
pub struct Assembled {
    /// Rows and columns: the basis functions.
    pub size: usize,
    /// Where each row starts in `indices` (size + 1 entries).
    pub indptr: Vec<u64>,
    /// The column of each stored entry.
    pub indices: Vec<u32>,
    /// Per operator, the value of each stored entry.
    pub values: Vec<Vec<f64>>,
}

/// Rows over the basis, one per point, sharing one pattern (columns sorted within each row).
#[derive(Clone, Debug, PartialEq)]
pub struct SparseRows {
    /// Columns: the basis functions.
    pub columns: usize,
    /// Where each row starts in `indices` (rows + 1 entries).
    pub indptr: Vec<u64>,
    /// The column of each stored entry.
    pub indices: Vec<u32>,
    /// Per quantity (the value, then the gradient's x, y, z when asked for), each stored entry's.
    pub values: Vec<Vec<f64>>,
}

/// A tensor Gauss rule on every patch, with the surface points and the weights times the area
/// element, so that `Σ weights[q] f(positions[q])` approximates `∫_Γ f`.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadraturePoints {
    /// The patch of each point.
    pub patches: Vec<u32>,
    /// Its u.
    pub u: Vec<f64>,
    /// Its v.
    pub v: Vec<f64>,
    /// Gauss weight times the area element.
    pub weights: Vec<f64>,
    /// Its position on the surface.
    pub positions: Vec<[f64; 3]>,
}

/// A function of the basis at one point: value, surface gradient, tangential Hessian
/// (row-major) and Laplace–Beltrami; the derivatives are NaN where the metric is singular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FunctionValues {
    /// The function's value.
    pub value: f64,
    /// Its surface gradient.
    pub gradient: [f64; 3],
    /// Its tangential Hessian, row-major.
    pub hessian: [[f64; 3]; 3],
    /// Its Laplace–Beltrami.
    pub laplacian: f64,
}

/// The basis functions' count and each mesh vertex's function: the vertices of the prepared
/// mesh, so that a crease vertex's copies on the two sides share one function (continuous
/// across the crease, as the surface is).
struct Degrees<'a> {
    origin: Option<&'a [u32]>,
    count: usize,
}

impl<'a> Degrees<'a> {
    fn of(surface: &'a Surface) -> Self {
        Self { origin: surface.vertex_origin(), count: surface.prepared().vertex_count() }
    }
    fn of_vertex(&self, vertex: u32) -> u32 {
        self.origin.map_or(vertex, |origin| origin[vertex as usize])
    }
}

/// Gauss rules by number of points, made once each.
struct Rules {
    per_direction: Option<usize>,
    by_points: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Rules {
    /// `per_direction` points along u and v on every patch, or (None) degree + 2, which
    /// integrates the mass matrix of a patch with affine geometry exactly with a margin of one.
    fn new(surface: &Surface, per_direction: Option<usize>) -> IgaResult<Self> {
        let most = match per_direction {
            Some(n) => gauss_legendre(n).map(|_| n)?,
            None => surface.patches().degrees().iter().map(|&d| d as usize + 2).max().unwrap_or(5),
        };
        let by_points = (0..=most).map(|n| if n == 0 { Ok((vec![], vec![])) } else { gauss_legendre(n) }).collect::<IgaResult<_>>()?;
        Ok(Self { per_direction, by_points })
    }
    fn of(&self, kind: PatchBasis) -> &(Vec<f64>, Vec<f64>) {
        let degree = match kind {
            PatchBasis::CubicBSpline => 3,
            PatchBasis::Bernstein(d) => d as usize,
        };
        &self.by_points[self.per_direction.unwrap_or(degree + 2)]
    }
}

/// Patches a batch of the parallel assembly computes before they are added up in order: enough
/// to keep the threads busy, few enough that their local matrices stay in the cache's reach.
const PATCHES_PER_BATCH: usize = 4096;

/// The patches integrated over: `domain` (strictly increasing patch ids), or every patch.
fn domain_patches(surface: &Surface, domain: Option<&[u32]>) -> IgaResult<Vec<u32>> {
    let patch_count = surface.patches().patch_count();
    let Some(domain) = domain else { return Ok((0..patch_count as u32).collect()) };
    for (index, &patch) in domain.iter().enumerate() {
        if patch as usize >= patch_count {
            return Err(IgaError::DomainOutOfRange { index, patch: patch as i64, patch_count });
        }
        if index > 0 && domain[index - 1] >= patch {
            return Err(IgaError::UnsortedDomain { index, patch: patch as i64 });
        }
    }
    Ok(domain.to_vec())
}

/// The matrices of `operators` over the basis (size: vertices of `Surface::prepared`), by a
/// tensor Gauss rule of `per_direction` points on each patch (None: degree + 2), integrated
/// over the patches of `domain` (None: all). Functions that vanish on the domain have empty
/// rows.
pub fn assemble(surface: &Surface, operators: &[Operator], per_direction: Option<usize>, domain: Option<&[u32]>) -> IgaResult<Assembled> {
    let rules = Rules::new(surface, per_direction)?;
    let domain = domain_patches(surface, domain)?;
    let degrees = Degrees::of(surface);
    surface.operator().remember_bspline_grids();
    let patch_degrees: Vec<Vec<u32>> = domain
        .par_iter()
        .map(|&p| PatchFunctions::new(surface, p as usize).vertices().iter().map(|&w| degrees.of_vertex(w)).collect())
        .collect();
    let (indptr, indices) = pattern(degrees.count, &patch_degrees);
    let mut values = vec![vec![0.0; indices.len()]; operators.len()];
    let positions = surface.mesh().positions();
    for first in (0..domain.len()).step_by(PATCHES_PER_BATCH) {
        let last = domain.len().min(first + PATCHES_PER_BATCH);
        let batch: Vec<(Vec<u32>, Vec<Vec<f64>>)> = (first..last)
            .into_par_iter()
            .map(|k| Ok(folded(&patch_degrees[k], local_matrices(surface, domain[k] as usize, operators, &rules, positions)?)))
            .collect::<IgaResult<_>>()?;
        for (dofs, local) in &batch {
            let n = dofs.len();
            for (a, &row) in dofs.iter().enumerate() {
                let columns = &indices[indptr[row as usize] as usize..indptr[row as usize + 1] as usize];
                let start = indptr[row as usize] as usize;
                for (b, &column) in dofs.iter().enumerate() {
                    // The pattern holds every pair of one patch's functions, by construction.
                    let at = start + columns.binary_search(&column).expect("the pattern holds every pair of a patch's functions");
                    for (matrix, local) in values.iter_mut().zip(local) {
                        matrix[at] += local[a * n + b];
                    }
                }
            }
        }
    }
    Ok(Assembled { size: degrees.count, indptr, indices, values })
}

/// The pattern of the matrices: i and j are coupled where one patch has both functions.
fn pattern(size: usize, patch_degrees: &[Vec<u32>]) -> (Vec<u64>, Vec<u32>) {
    let mut starts = vec![0usize; size + 1];
    for dofs in patch_degrees {
        for &w in dofs {
            starts[w as usize + 1] += 1;
        }
    }
    for w in 0..size {
        starts[w + 1] += starts[w];
    }
    let mut patches_of = vec![0u32; starts[size]];
    let mut next = starts.clone();
    for (p, dofs) in patch_degrees.iter().enumerate() {
        for &w in dofs {
            patches_of[next[w as usize]] = p as u32;
            next[w as usize] += 1;
        }
    }
    let rows: Vec<Vec<u32>> = (0..size)
        .into_par_iter()
        .map(|w| {
            let mut columns: Vec<u32> = patches_of[starts[w]..starts[w + 1]].iter().flat_map(|&p| patch_degrees[p as usize].iter().copied()).collect();
            columns.sort_unstable();
            columns.dedup();
            columns
        })
        .collect();
    let mut indptr = Vec::with_capacity(size + 1);
    indptr.push(0u64);
    for row in &rows {
        indptr.push(indptr[indptr.len() - 1] + row.len() as u64);
    }
    (indptr, rows.concat())
}

/// Local matrices over a patch's distinct functions: a function with several stencil slots (a
/// vertex named twice, or crease copies of one vertex) gets the sum of their rows and columns,
/// each entry of the upper triangle summed slot by slot in increasing order and mirrored, so
/// that the global matrix, one term per patch and entry, is symmetric to the bit.
fn folded(slot_dofs: &[u32], local: Vec<Vec<f64>>) -> (Vec<u32>, Vec<Vec<f64>>) {
    let mut dofs = slot_dofs.to_vec();
    dofs.sort_unstable();
    dofs.dedup();
    if dofs.len() == slot_dofs.len() {
        return (slot_dofs.to_vec(), local);
    }
    let (n, m) = (slot_dofs.len(), dofs.len());
    let slots_of: Vec<Vec<usize>> = dofs.iter().map(|d| (0..n).filter(|&a| slot_dofs[a] == *d).collect()).collect();
    let matrices = local
        .iter()
        .map(|matrix| {
            let mut out = vec![0.0; m * m];
            for i in 0..m {
                for j in i..m {
                    let sum: f64 = slots_of[i].iter().flat_map(|&a| slots_of[j].iter().map(move |&b| matrix[a * n + b])).sum();
                    out[i * m + j] = sum;
                    out[j * m + i] = sum;
                }
            }
            out
        })
        .collect();
    (dofs, matrices)
}

/// Per operator, the dense matrix over one patch's slot functions (slot a, slot b at a n + b).
fn local_matrices(surface: &Surface, patch: usize, operators: &[Operator], rules: &Rules, positions: &[[f64; 3]]) -> IgaResult<Vec<Vec<f64>>> {
    let functions = PatchFunctions::new(surface, patch);
    let n = functions.len();
    let (nodes, weights) = rules.of(surface.patches().evaluation_basis(patch));
    let mut jets: Vec<Jet> = vec![[0.0; 6]; n];
    let mut terms = vec![0.0; 3 * n];
    let mut local = vec![vec![0.0; n * n]; operators.len()];
    for (&u, &wu) in nodes.iter().zip(weights) {
        for (&v, &wv) in nodes.iter().zip(weights) {
            functions.jets(u, v, &mut jets);
            let frame = TangentFrame::new(&functions.geometry(&jets, positions)).ok_or(IgaError::DegenerateMetric { patch, u, v })?;
            let weight = wu * wv * frame.area;
            for (operator, matrix) in operators.iter().zip(local.iter_mut()) {
                // Each function's factor of the integrand: value, gradient, or Laplacian.
                let width = match operator {
                    Operator::Mass => {
                        terms.iter_mut().zip(&jets).for_each(|(t, jet)| *t = jet[0]);
                        1
                    }
                    Operator::Stiffness => {
                        for (a, jet) in jets.iter().enumerate() {
                            terms[3 * a..3 * a + 3].copy_from_slice(&frame.gradient(jet));
                        }
                        3
                    }
                    Operator::Bilaplacian => {
                        terms.iter_mut().zip(&jets).for_each(|(t, jet)| *t = frame.laplacian(jet));
                        1
                    }
                };
                // The upper triangle only; the lower is its mirror (below), so the matrices
                // are symmetric to the bit.
                for a in 0..n {
                    let ta = &terms[width * a..width * a + width];
                    for b in a..n {
                        let tb = &terms[width * b..width * b + width];
                        let product: f64 = ta.iter().zip(tb).map(|(x, y)| x * y).sum();
                        matrix[a * n + b] += weight * product;
                    }
                }
            }
        }
    }
    for matrix in &mut local {
        for a in 0..n {
            for b in 0..a {
                matrix[a * n + b] = matrix[b * n + a];
            }
        }
    }
    Ok(local)
}

/// Checks a query's arrays: equal lengths, patch ids in range, parameters in [0, 1].
fn check_points(surface: &Surface, patches: &[i64], u: &[f64], v: &[f64], weights: Option<&[f64]>) -> IgaResult<()> {
    let n = patches.len();
    if u.len() != n || v.len() != n || weights.is_some_and(|w| w.len() != n) {
        return Err(IgaError::LengthMismatch { patches: n, u: u.len(), v: v.len(), weights: weights.map_or(n, <[f64]>::len) });
    }
    let patch_count = surface.patches().patch_count();
    for (index, ((&patch, &u), &v)) in patches.iter().zip(u).zip(v).enumerate() {
        if patch < 0 || patch as u64 >= patch_count as u64 {
            return Err(IgaError::PatchOutOfRange { index, patch, patch_count });
        }
        if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
            return Err(IgaError::ParameterOutOfRange { index, u, v });
        }
    }
    Ok(())
}

/// Points a task of the pointwise functions handles.
const POINTS_PER_TASK: usize = 4096;
/// Tasks of a load vector whose terms are held before they are added up (some 64 MB of terms).
const TASKS_PER_BATCH: usize = 64;

/// Refuses a result of `points` points at `bytes_per_point` that the machine cannot hold.
fn ensure_output(points: u128, bytes_per_point: u128, what: &str) -> IgaResult<()> {
    crate::mesh::limits::ensure_memory(points * bytes_per_point, || format!("{what} at {points} points"))
        .map_err(|error| IgaError::TooLarge(error.to_string()))
}

/// The basis functions nonzero at one point, with their jets: (function, jet) with repeated
/// functions summed, sorted by function; and the surface's tangent frame there.
fn functions_at(surface: &Surface, degrees: &Degrees, patch: usize, u: f64, v: f64) -> (Vec<(u32, Jet)>, Option<TangentFrame>) {
    let functions = PatchFunctions::new(surface, patch);
    let mut jets: Vec<Jet> = vec![[0.0; 6]; functions.len()];
    functions.jets(u, v, &mut jets);
    let frame = TangentFrame::new(&functions.geometry(&jets, surface.mesh().positions()));
    let mut terms: Vec<(u32, Jet)> = functions.vertices().iter().map(|&w| degrees.of_vertex(w)).zip(jets).collect();
    terms.sort_by_key(|t| t.0);
    let mut summed: Vec<(u32, Jet)> = Vec::with_capacity(terms.len());
    for (w, jet) in terms {
        match summed.last_mut() {
            Some((last, sum)) if *last == w => sum.iter_mut().zip(jet).for_each(|(s, j)| *s += j),
            _ => summed.push((w, jet)),
        }
    }
    (summed, frame)
}

/// Walks the points `range` of a query in order, computing each point's slot jets and tangent
/// frame, the patch's functions made once for each run of points on one patch (a Gauss rule's
/// points come patch by patch), and calls `visit(q, functions, jets, frame)`.
fn for_each_point(
    surface: &Surface,
    patches: &[i64],
    u: &[f64],
    v: &[f64],
    range: std::ops::Range<usize>,
    mut visit: impl FnMut(usize, &PatchFunctions, &[Jet], Option<TangentFrame>),
) {
    let positions = surface.mesh().positions();
    let mut current: Option<(i64, PatchFunctions)> = None;
    let mut jets: Vec<Jet> = Vec::new();
    for q in range {
        if current.as_ref().is_none_or(|(patch, _)| *patch != patches[q]) {
            current = Some((patches[q], PatchFunctions::new(surface, patches[q] as usize)));
        }
        let Some((_, functions)) = current.as_ref() else { continue };
        jets.resize(functions.len(), [0.0; 6]);
        functions.jets(u[q], v[q], &mut jets);
        let frame = TangentFrame::new(&functions.geometry(&jets, positions));
        visit(q, functions, &jets, frame);
    }
}

/// `b_i = Σ_q weights[q] φ_i(patch_q, u_q, v_q)`: with weights = quadrature weight × area ×
/// f(x_q), the load vector `∫ f φ_i`.
pub fn integrate_against_basis(surface: &Surface, patches: &[i64], u: &[f64], v: &[f64], weights: &[f64]) -> IgaResult<Vec<f64>> {
    check_points(surface, patches, u, v, Some(weights))?;
    let degrees = Degrees::of(surface);
    // Each task lists its terms in point and slot order; one thread adds them up in that order,
    // a batch of tasks at a time, so that the terms held at once stay bounded.
    let mut load = vec![0.0; degrees.count];
    for batch in (0..patches.len()).step_by(POINTS_PER_TASK * TASKS_PER_BATCH) {
        let end = patches.len().min(batch + POINTS_PER_TASK * TASKS_PER_BATCH);
        let parts: Vec<Vec<(u32, f64)>> = (batch..end)
            .into_par_iter()
            .step_by(POINTS_PER_TASK)
            .map(|first| {
                let mut part = Vec::new();
                for_each_point(surface, patches, u, v, first..end.min(first + POINTS_PER_TASK), |q, functions, jets, _| {
                    part.extend(functions.vertices().iter().zip(jets).map(|(&w, jet)| (degrees.of_vertex(w), weights[q] * jet[0])));
                });
                part
            })
            .collect();
        for (w, value) in parts.into_iter().flatten() {
            load[w as usize] += value;
        }
    }
    Ok(load)
}

/// The function `Σ_i coefficients[i] φ_i` at each point.
pub fn evaluate_function(surface: &Surface, coefficients: &[f64], patches: &[i64], u: &[f64], v: &[f64]) -> IgaResult<Vec<FunctionValues>> {
    check_points(surface, patches, u, v, None)?;
    let degrees = Degrees::of(surface);
    if coefficients.len() != degrees.count {
        return Err(IgaError::CoefficientCount { what: "coefficients", expected: degrees.count, got: coefficients.len() });
    }
    ensure_output(patches.len() as u128, 2 * std::mem::size_of::<FunctionValues>() as u128, "a function's values")?;
    let parts: Vec<Vec<FunctionValues>> = (0..patches.len())
        .into_par_iter()
        .step_by(POINTS_PER_TASK)
        .map(|first| {
            let mut part = Vec::with_capacity(POINTS_PER_TASK);
            for_each_point(surface, patches, u, v, first..patches.len().min(first + POINTS_PER_TASK), |_, functions, jets, frame| {
                let mut jet = [0.0; 6];
                for (&w, term) in functions.vertices().iter().zip(jets) {
                    let c = coefficients[degrees.of_vertex(w) as usize];
                    jet.iter_mut().zip(term).for_each(|(s, t)| *s += c * t);
                }
                part.push(match frame {
                    Some(frame) => FunctionValues { value: jet[0], gradient: frame.gradient(&jet), hessian: frame.hessian(&jet), laplacian: frame.laplacian(&jet) },
                    None => FunctionValues { value: jet[0], gradient: [f64::NAN; 3], hessian: [[f64::NAN; 3]; 3], laplacian: f64::NAN },
                });
            });
            part
        })
        .collect();
    Ok(parts.concat())
}

/// The basis at points, one row a point: values, and with `gradients` the surface gradient's
/// x, y and z components too (NaN rows where the metric is singular).
pub fn basis_at_points(surface: &Surface, patches: &[i64], u: &[f64], v: &[f64], gradients: bool) -> IgaResult<SparseRows> {
    check_points(surface, patches, u, v, None)?;
    // A row holds up to a stencil's functions (36 control points of a biquintic patch mix at most
    // some 2N + 8 of them; 64 is a generous bound), each an index and up to four values, twice.
    ensure_output(patches.len() as u128, 2 * 64 * (4 + 4 * 8), "the basis")?;
    let degrees = Degrees::of(surface);
    let rows: Vec<(Vec<u32>, Vec<[f64; 4]>)> = (0..patches.len())
        .into_par_iter()
        .with_min_len(POINTS_PER_TASK / 4)
        .map(|q| {
            let (terms, frame) = functions_at(surface, &degrees, patches[q] as usize, u[q], v[q]);
            let values = terms
                .iter()
                .map(|(_, jet)| {
                    let g = frame.map_or([f64::NAN; 3], |f| f.gradient(jet));
                    [jet[0], g[0], g[1], g[2]]
                })
                .collect();
            (terms.into_iter().map(|t| t.0).collect(), values)
        })
        .collect();
    let mut indptr = Vec::with_capacity(rows.len() + 1);
    indptr.push(0u64);
    let mut indices = Vec::new();
    let mut values = vec![Vec::new(); if gradients { 4 } else { 1 }];
    for (columns, row) in rows {
        indices.extend_from_slice(&columns);
        indptr.push(indices.len() as u64);
        for (k, component) in values.iter_mut().enumerate() {
            component.extend(row.iter().map(|r| r[k]));
        }
    }
    Ok(SparseRows { columns: degrees.count, indptr, indices, values })
}

/// The Gauss points of every patch of `domain` (None: all; `per_direction` along u and v,
/// None: degree + 2), patch by patch, u-major, with weights that include the area element.
pub fn quadrature_points(surface: &Surface, per_direction: Option<usize>, domain: Option<&[u32]>) -> IgaResult<QuadraturePoints> {
    let rules = Rules::new(surface, per_direction)?;
    let positions = surface.mesh().positions();
    let domain = domain_patches(surface, domain)?;
    let points: u128 = domain.iter().map(|&p| rules.of(surface.patches().evaluation_basis(p as usize)).0.len().pow(2) as u128).sum();
    // Each point: patch, u, v, weight, position, held twice while the parts are joined.
    ensure_output(points, 2 * (4 + 8 * 3 + 24), "a Gauss rule")?;
    let parts: Vec<IgaResult<QuadraturePoints>> = domain
        .into_par_iter()
        .map(|patch| {
            let patch = patch as usize;
            let functions = PatchFunctions::new(surface, patch);
            let (nodes, weights) = rules.of(surface.patches().evaluation_basis(patch));
            let mut jets: Vec<Jet> = vec![[0.0; 6]; functions.len()];
            let mut part = QuadraturePoints { patches: vec![], u: vec![], v: vec![], weights: vec![], positions: vec![] };
            for (&u, &wu) in nodes.iter().zip(weights) {
                for (&v, &wv) in nodes.iter().zip(weights) {
                    functions.jets(u, v, &mut jets);
                    let frame = TangentFrame::new(&functions.geometry(&jets, positions)).ok_or(IgaError::DegenerateMetric { patch, u, v })?;
                    part.patches.push(patch as u32);
                    part.u.push(u);
                    part.v.push(v);
                    part.weights.push(wu * wv * frame.area);
                    part.positions.push(frame.point);
                }
            }
            Ok(part)
        })
        .collect();
    let mut all = QuadraturePoints { patches: vec![], u: vec![], v: vec![], weights: vec![], positions: vec![] };
    for part in parts {
        let part = part?;
        all.patches.extend(part.patches);
        all.u.extend(part.u);
        all.v.extend(part.v);
        all.weights.extend(part.weights);
        all.positions.extend(part.positions);
    }
    Ok(all)
}
