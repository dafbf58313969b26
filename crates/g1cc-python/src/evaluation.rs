//! Evaluation plumbing: numpy outputs written in place with the GIL released, part by part.

use g1cc::patches::evaluation::{
    check_points, evaluate_checked_points, evaluate_grids, CurvatureOutputs, CurvatureWriter, DerivativeWriter, NormalWriter, PointError,
    PointWriter,
};
use g1cc::patches::BezierPatches;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{exceptions, point_error};

/// The fresh outputs of one call (of one element type), cut one after the other from a single
/// allocation, each a C-contiguous array whose base is that block (so the block lives while
/// any of them does).
///
/// Why one block: a call's outputs are several arrays of megabytes (six for curvatures), and
/// freeing several such arrays at once leaves more free memory on top of the C heap than
/// glibc keeps (its trim threshold follows the largest single block freed), so it hands the
/// pages back and the next call takes a page fault every 4 KiB, about 4 µs each on a VM:
/// 75 ns a point for curvatures at 100 000 points, as long as computing them. One block
/// raises that threshold to the whole output, and blocks of 4 MiB or more get numpy's
/// transparent-huge-page advice as a whole.
///
/// Blocks of [`RECYCLED_MIN_BYTES`] or more are recycled (see [`RecycledBlock`]).
pub(crate) struct OutputBlock<'py, T: numpy::Element> {
    /// What the arrays cut from the block keep alive: the numpy array that holds the entries,
    /// or the [`RecycledBlock`] that owns it.
    base: Bound<'py, PyAny>,
    start: *mut T,
    entries: usize,
    taken: usize,
}

/// Output blocks at least this large are recycled: glibc serves every allocation above 32 MiB
/// (the most its mmap threshold rises to on 64-bit systems) with fresh pages from the kernel,
/// which zeroes each one on first write. On the VM measured, that was a quarter of a call:
/// second derivatives of 631 808 shuffled points on the 10k torus took 63 ns a point into fresh
/// arrays and 47 into arrays given with `out=`.
const RECYCLED_MIN_BYTES: usize = 32 << 20;

/// Larger blocks are freed as any array is: a freed block waits in [`RECYCLED`] until a call
/// of about its size reuses it, so this bounds the memory kept that no array holds.
const RECYCLED_MAX_BYTES: usize = 256 << 20;

/// How many freed blocks wait for reuse: two, for the usual loop `result = surface.f(...)`,
/// which makes the next result while the previous one still lives and then frees it.
const RECYCLED_BLOCKS: usize = 2;

/// Freed output blocks, most recently freed last.
static RECYCLED: std::sync::Mutex<Vec<Py<PyArray1<f64>>>> = std::sync::Mutex::new(Vec::new());

/// The owner of a recycled output block: the base of every array cut from it. When the last
/// of those arrays is freed, Python frees this object and the block goes to [`RECYCLED`]
/// (pushing out the block freed longest ago) instead of back to the allocator, so the next call
/// of about its size writes pages already mapped.
#[pyclass(frozen, module = "g1cc._core")]
struct RecycledBlock {
    block: Option<Py<PyArray1<f64>>>,
}

impl Drop for RecycledBlock {
    fn drop(&mut self) {
        if let Some(block) = self.block.take() {
            let mut recycled = RECYCLED.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            if recycled.len() == RECYCLED_BLOCKS {
                recycled.remove(0);
            }
            recycled.push(block);
        }
    }
}

/// A freed block of `words` float64 entries or a quarter more, the smallest there is, taken
/// out of [`RECYCLED`].
fn recycled_block<'py>(py: Python<'py>, words: usize) -> Option<Bound<'py, PyArray1<f64>>> {
    let mut recycled = RECYCLED.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let fits = |block: &Py<PyArray1<f64>>| (words..=words + words / 4).contains(&block.bind(py).len());
    let best = (0..recycled.len()).filter(|&i| fits(&recycled[i])).min_by_key(|&i| recycled[i].bind(py).len())?;
    Some(recycled.remove(best).into_bound(py))
}

/// The bytes of each freed output block waiting for reuse, freed longest ago first; for the
/// tests of recycling.
#[pyfunction]
pub(crate) fn _recycled_output_blocks(py: Python<'_>) -> Vec<usize> {
    let recycled = RECYCLED.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    recycled.iter().map(|block| block.bind(py).len() * size_of::<f64>()).collect()
}

impl<'py, T: numpy::Element> OutputBlock<'py, T> {
    /// A block of `entries`, for the caller to cut entirely into arrays and fill before any
    /// of them reaches Python.
    pub(crate) fn new(py: Python<'py>, entries: usize) -> PyResult<Self> {
        const { assert!(align_of::<T>() <= align_of::<f64>() && size_of::<f64>() % size_of::<T>() == 0) };
        let bytes = entries * size_of::<T>();
        if !(RECYCLED_MIN_BYTES..=RECYCLED_MAX_BYTES).contains(&bytes) {
            // SAFETY: every entry belongs to an array cut below, which its caller fills.
            let block = unsafe { PyArray1::<T>::new(py, [entries], false) };
            let start = block.data();
            return Ok(Self { base: block.into_any(), start, entries, taken: 0 });
        }
        let words = bytes.div_ceil(size_of::<f64>());
        // SAFETY: as above (the entries of a recycled block are overwritten as well).
        let block = recycled_block(py, words).unwrap_or_else(|| unsafe { PyArray1::<f64>::new(py, [words], false) });
        // The block holds float64 entries, whose alignment and size suit every `T` (asserted).
        let start = block.data().cast::<T>();
        let owner = Bound::new(py, RecycledBlock { block: Some(block.unbind()) })?;
        Ok(Self { base: owner.into_any(), start, entries, taken: 0 })
    }

    /// The next entries of the block as a C-contiguous array of `shape`. Every caller sizes
    /// the block from the counts it then cuts, so cutting past its end is a mistake in this
    /// file (the assertion keeps it from becoming a view beyond the block), never bad input.
    pub(crate) fn take<D: numpy::ndarray::Dimension>(&mut self, shape: D) -> Bound<'py, numpy::PyArray<T, D>> {
        let size = shape.size();
        let total = self.entries;
        assert!(self.taken + size <= total, "output block of {total} entries cut past its end");
        // SAFETY: entries taken..taken+size lie in the block, which is C-contiguous and owned
        // here only; the view keeps the block's owner alive as its base, and the block is
        // never resized.
        unsafe {
            let start = self.start.add(self.taken);
            self.taken += size;
            let view = numpy::ndarray::ArrayView::from_shape_ptr(shape, start as *const T);
            numpy::PyArray::borrow_from_array(&view, self.base.clone())
        }
    }

    /// The next `n` entries as an (n,) array.
    pub(crate) fn scalars(&mut self, n: usize) -> Bound<'py, PyArray1<T>> {
        self.take(numpy::ndarray::Ix1(n))
    }

    /// The next `3n` entries as an (n, 3) array.
    pub(crate) fn points(&mut self, n: usize) -> Bound<'py, PyArray2<T>> {
        self.take(numpy::ndarray::Ix2(n, 3))
    }
}

/// The entries of a fresh C-contiguous (n, 3) array as points (no other reference to it exists
/// yet, so the mutable view is unique).
pub(crate) fn points_mut<'a, T: numpy::Element>(array: &'a Bound<'_, PyArray2<T>>) -> &'a mut [[T; 3]] {
    // SAFETY: arrays from `OutputBlock` (views of distinct entries of one block) are C-contiguous, not yet seen by Python, and laid out as n rows of 3 entries.
    unsafe {
        let flat = array.as_slice_mut().expect("a fresh array is contiguous");
        std::slice::from_raw_parts_mut(flat.as_mut_ptr().cast::<[T; 3]>(), flat.len() / 3)
    }
}

pub(crate) fn scalars_mut<'a, T: numpy::Element>(array: &'a Bound<'_, PyArray1<T>>) -> &'a mut [T] {
    // SAFETY: as `points_mut`.
    unsafe { array.as_slice_mut().expect("a fresh array is contiguous") }
}

/// What one evaluation call computes, for any writer: points or grids.
/// Points evaluated per part of a call: the GIL is released while a part runs, and Ctrl-C is
/// looked at between parts (a part takes tens of milliseconds), so a long call answers it
/// promptly with `KeyboardInterrupt`.
pub(crate) const POINTS_PER_PART: usize = 1 << 20;

pub(crate) trait Evaluation: Sync {
    /// Points the outputs hold.
    fn len(&self) -> usize;
    /// Evaluates every point into `writer`, part after part.
    fn run<W: PointWriter>(&self, py: Python<'_>, writer: &W) -> PyResult<()>;
}

/// Runs `part(range, writer of that range)` over `0..count` in parts of `per_part`, each with
/// the GIL released, checking for signals between them.
pub(crate) fn in_parts<W: PointWriter>(
    py: Python<'_>,
    count: usize,
    per_part: usize,
    points_per_item: usize,
    writer: &W,
    part: impl Fn(std::ops::Range<usize>, &W) -> Result<(), PointError> + Sync,
) -> PyResult<()> {
    let mut start = 0;
    loop {
        let range = start..count.min(start + per_part.max(1));
        let Some(piece) = writer.part(range.start * points_per_item, range.len() * points_per_item) else {
            return Err(point_error(PointError::OutputSize { name: "outputs", got: writer.len(), expected: count * points_per_item }));
        };
        py.detach(|| part(range.clone(), &piece)).map_err(point_error)?;
        py.check_signals()?;
        start = range.end;
        if start >= count {
            return Ok(());
        }
    }
}

/// Scattered points (patch, u, v), read from numpy's arrays in place.
pub(crate) struct Points<'a> {
    pub(crate) patches: &'a BezierPatches,
    pub(crate) ids: &'a [i64],
    pub(crate) u: &'a [f64],
    pub(crate) v: &'a [f64],
}

impl Evaluation for Points<'_> {
    fn len(&self) -> usize {
        self.ids.len()
    }
    fn run<W: PointWriter>(&self, py: Python<'_>, writer: &W) -> PyResult<()> {
        // The whole query is checked first, so that a bad point anywhere writes nothing.
        let (ids, u, v) = (self.ids, self.u, self.v);
        let checked = py.detach(|| check_points(self.patches.patch_count(), ids, u, v)).map_err(point_error)?;
        in_parts(py, ids.len(), POINTS_PER_PART, 1, writer, |r, piece| match checked.part(r) {
            Some(part) => evaluate_checked_points(self.patches, part, piece),
            None => Err(PointError::LengthMismatch { ids: ids.len(), u: u.len(), v: v.len() }),
        })
    }
}

/// A k×k grid on each patch of a selection (all patches when `None`).
pub(crate) struct Grids<'a> {
    pub(crate) patches: &'a BezierPatches,
    pub(crate) selection: Option<&'a [u32]>,
    pub(crate) samples: usize,
}

impl Evaluation for Grids<'_> {
    fn len(&self) -> usize {
        self.selection.map_or(self.patches.patch_count(), <[u32]>::len) * self.samples * self.samples
    }
    fn run<W: PointWriter>(&self, py: Python<'_>, writer: &W) -> PyResult<()> {
        let per_patch = self.samples * self.samples;
        let count = self.selection.map_or(self.patches.patch_count(), <[u32]>::len);
        in_parts(py, count, POINTS_PER_PART / per_patch.max(1), per_patch, writer, |r, piece| match self.selection {
            Some(selection) => evaluate_grids(self.patches, Some(&selection[r]), self.samples, piece),
            None => {
                let ids: Vec<u32> = (r.start as u32..r.end as u32).collect();
                evaluate_grids(self.patches, Some(&ids), self.samples, piece)
            }
        })
    }
}

pub(crate) fn contiguous<'a, T: numpy::Element>(array: &'a PyReadonlyArray1<'_, T>, name: &str) -> PyResult<&'a [T]> {
    array.as_slice().map_err(|_| exceptions::new_err("UsageError", format!("{name} must be a contiguous 1-D array")))
}

/// [P], [P, Pu, Pv] or [P, Pu, Pv, Puu, Puv, Pvv] by `order`, each a fresh (n, 3) array filled
/// with the GIL released.
/// With `out`, the given (n, 3) float64 C-contiguous arrays are written instead (and
/// returned): they are borrowed for writing, so an array given twice, or sharing memory with
/// the inputs, is refused by numpy's borrow checking.
pub(crate) fn derivative_arrays<'py>(
    py: Python<'py>,
    order: usize,
    evaluation: &impl Evaluation,
    out: Option<Vec<Bound<'py, PyArray2<f64>>>>,
) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
    if order > 2 {
        return Err(exceptions::new_err("UsageError", format!("derivatives must be 0, 1 or 2, not {order}")));
    }
    let n = evaluation.len();
    let wanted = [1, 3, 6][order];
    let Some(given) = out else {
        let mut block = OutputBlock::<f64>::new(py, wanted * 3 * n)?;
        let arrays: Vec<_> = (0..wanted).map(|_| block.points(n)).collect();
        let outputs = arrays.iter().map(|array| points_mut(array)).collect();
        write_derivatives(py, order, evaluation, outputs)?;
        return Ok(arrays);
    };
    if given.len() != wanted {
        return Err(exceptions::new_err("UsageError", format!("out must hold {wanted} arrays for derivatives={order}, not {}", given.len())));
    }
    let mut borrows = Vec::with_capacity(given.len());
    for array in &given {
        if array.shape() != [n, 3] {
            return Err(exceptions::new_err("UsageError", format!("out arrays must have shape ({n}, 3), not {:?}", array.shape())));
        }
    }
    if n == 0 {
        // Nothing to write (and the empty arrays of one fresh result all lie at one address,
        // which numpy's borrow checking would take for aliasing).
        return Ok(given);
    }
    for array in &given {
        borrows.push(array.try_readwrite().map_err(|e| exceptions::new_err("UsageError", format!("out: {e}")))?);
    }
    let mut outputs: Vec<&mut [[f64; 3]]> = Vec::with_capacity(borrows.len());
    for borrow in borrows.iter_mut() {
        let flat = borrow.as_slice_mut().map_err(|_| exceptions::new_err("UsageError", "out arrays must be C-contiguous"))?;
        // SAFETY: n rows of 3 contiguous float64 each, borrowed for writing above.
        outputs.push(unsafe { std::slice::from_raw_parts_mut(flat.as_mut_ptr().cast::<[f64; 3]>(), n) });
    }
    write_derivatives(py, order, evaluation, outputs)?;
    drop(borrows);
    Ok(given)
}

/// Evaluates derivatives up to `order` into `outputs` (one (n, 3) slice per derivative).
fn write_derivatives(py: Python<'_>, order: usize, evaluation: &impl Evaluation, outputs: Vec<&mut [[f64; 3]]>) -> PyResult<()> {
    let n = evaluation.len();
    match order {
        0 => evaluation.run(py, &DerivativeWriter::<0>::new(outputs, n).map_err(point_error)?)?,
        1 => evaluation.run(py, &DerivativeWriter::<1>::new(outputs, n).map_err(point_error)?)?,
        _ => evaluation.run(py, &DerivativeWriter::<2>::new(outputs, n).map_err(point_error)?)?,
    }
    Ok(())
}

pub(crate) fn normal_array<'py>(py: Python<'py>, evaluation: &impl Evaluation) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = evaluation.len();
    let array = OutputBlock::<f64>::new(py, 3 * n)?.points(n);
    let normals = points_mut(&array);
    let writer = NormalWriter::new(normals, n).map_err(point_error)?;
    evaluation.run(py, &writer)?;
    warn_of_vanished_normals(py, writer.vanished(), n)?;
    Ok(array)
}

/// One `g1cc.DegenerateNormalsWarning` when some of the `total` normals are zero: never a
/// silent zero normal.
pub(crate) fn warn_of_vanished_normals(py: Python<'_>, vanished: usize, total: usize) -> PyResult<()> {
    if vanished == 0 {
        return Ok(());
    }
    let message = format!(
        "{vanished} of {total} normals are zero: the tangents Pu, Pv vanish or are parallel there (coincident vertices, \
         or a corner of the mesh's boundary, where the boundary patches meet with parallel tangents)"
    );
    let category = py.get_type::<exceptions::DegenerateNormalsWarning>();
    PyErr::warn(py, &category, &std::ffi::CString::new(message).unwrap_or_default(), 1)
}

pub(crate) type CurvatureArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

pub(crate) fn curvature_arrays<'py>(py: Python<'py>, evaluation: &impl Evaluation) -> PyResult<CurvatureArrays<'py>> {
    let n = evaluation.len();
    // Every entry is written below before the arrays reach Python.
    let mut block = OutputBlock::<f64>::new(py, 10 * n)?;
    let (gauss, mean, k1, k2) = (block.scalars(n), block.scalars(n), block.scalars(n), block.scalars(n));
    let (direction1, direction2) = (block.points(n), block.points(n));
    let outputs = CurvatureOutputs {
        gauss: scalars_mut(&gauss),
        mean: scalars_mut(&mean),
        k1: scalars_mut(&k1),
        k2: scalars_mut(&k2),
        direction1: points_mut(&direction1),
        direction2: points_mut(&direction2),
    };
    evaluation.run(py, &CurvatureWriter::new(outputs, n).map_err(point_error)?)?;
    Ok((gauss, mean, k1, k2, direction1, direction2))
}

/// The most points one evaluation call writes (each at least 24 bytes): beyond it the call is
/// refused before anything is allocated.
pub(crate) const MAX_POINTS_PER_CALL: usize = 1 << 32;
