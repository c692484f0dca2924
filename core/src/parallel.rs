//! Deterministic parallel kernels: compute per item in parallel, reduce in a fixed order.
//!
//! Results are bitwise independent of the thread count because every item is computed by the
//! same sequential code, the work is cut into chunks of a fixed size (never by thread count),
//! and partial results are combined in item order, never in thread order.
//!
//! The fast path is [`Scatter`]: items (faces, cells) write their gradient entries into buffers
//! of one chunk each, at offsets fixed by the topology, with a scratch buffer per chunk and no
//! allocation per item; each vertex then sums its own entries in item order, in parallel over
//! vertices. That is the same sequence of additions as a serial scatter in item order, so the
//! result is bitwise that of the serial loop. (Measured on the 2-core VM: waking an idle rayon
//! worker costs 60–90 µs per parallel region, so a kernel uses as few regions as it can.)

use std::ops::Range;

use nalgebra::Vector3;
use rayon::prelude::*;

type V3 = Vector3<f64>;

/// Below this many items, parallel overhead exceeds the work.
const PARALLEL_THRESHOLD: usize = 256;

/// Items (or vertices) per parallel task: fixed, so the partition never depends on the threads.
pub const CHUNK: usize = 256;

/// The values and gradient entries of one chunk of consecutive items.
pub struct Chunk {
    pub items: Range<usize>,
    /// One value per item.
    pub values: Vec<f64>,
    /// The items' entries, item `i`'s at `offsets[i] − offsets[items.start]..`.
    pub entries: Vec<V3>,
}

impl Chunk {
    /// The entries of item `item` (in this chunk), given the offsets the chunk was filled with.
    pub fn item_entries<'a>(&'a self, offsets: &[usize], item: usize) -> &'a [V3] {
        let base = offsets[self.items.start];
        &self.entries[offsets[item] - base..offsets[item + 1] - base]
    }
}

/// Evaluates `f(item, scratch, out)` for every item, `out` being the item's entries
/// `offsets[item]..offsets[item + 1]` (zeroed) and `scratch` a buffer reused within a chunk.
/// Chunks of `CHUNK` items run in parallel (each allocating and zeroing its own buffers, so no
/// serial pass touches the entries); the chunks come back in item order.
pub fn fill_chunks(
    offsets: &[usize],
    f: impl Fn(usize, &mut Vec<V3>, &mut [V3]) -> f64 + Sync + Send,
) -> Vec<Chunk> {
    let items = offsets.len() - 1;
    let task = |k: usize| {
        let range = k * CHUNK..((k + 1) * CHUNK).min(items);
        let base = offsets[range.start];
        let mut entries = vec![V3::zeros(); offsets[range.end] - base];
        let mut scratch = Vec::with_capacity(16);
        let values = range
            .clone()
            .map(|item| {
                let out = &mut entries[offsets[item] - base..offsets[item + 1] - base];
                f(item, &mut scratch, out)
            })
            .collect();
        Chunk {
            items: range,
            values,
            entries,
        }
    };
    let chunks = items.div_ceil(CHUNK);
    if items >= PARALLEL_THRESHOLD {
        (0..chunks).into_par_iter().map(task).collect()
    } else {
        (0..chunks).map(task).collect()
    }
}

/// Sums `f(item, scratch)` over items in item order (computed in parallel chunks).
pub fn sum_ordered(items: usize, f: impl Fn(usize, &mut Vec<V3>) -> f64 + Sync + Send) -> f64 {
    let offsets = vec![0; items + 1];
    let chunks = fill_chunks(&offsets, |item, scratch, _| f(item, scratch));
    chunks.iter().flat_map(|c| &c.values).sum()
}

/// Fills `values[i]` and item i's entries `entries[offsets[i] − offsets[0]..offsets[i+1] − offsets[0]]`
/// with `f(i, scratch, out)` for every item i < `values.len()`, in parallel chunks of `CHUNK`
/// items that write straight into the caller's buffers (one parallel region, no copy). Each
/// item runs the same sequential code whatever the thread count, so the result is bitwise fixed.
pub fn fill_in_place<T: Send>(
    offsets: &[usize],
    values: &mut [f64],
    entries: &mut [T],
    f: impl Fn(usize, &mut Vec<V3>, &mut [T]) -> f64 + Sync + Send,
) {
    let items = values.len();
    assert_eq!(
        offsets.len(),
        items + 1,
        "one offset per item and one past the end"
    );
    assert_eq!(
        entries.len(),
        offsets[items] - offsets[0],
        "entries must match the offsets"
    );
    let mut tasks = Vec::with_capacity(items.div_ceil(CHUNK));
    let (mut rest_values, mut rest_entries) = (values, entries);
    for start in (0..items).step_by(CHUNK) {
        let end = (start + CHUNK).min(items);
        let (v, vr) = rest_values.split_at_mut(end - start);
        let (e, er) = rest_entries.split_at_mut(offsets[end] - offsets[start]);
        tasks.push((start, v, e));
        (rest_values, rest_entries) = (vr, er);
    }
    let task = |(start, v, e): (usize, &mut [f64], &mut [T])| {
        let base = offsets[start];
        let mut scratch = Vec::with_capacity(16);
        for (k, value) in v.iter_mut().enumerate() {
            let item = start + k;
            let out = &mut e[offsets[item] - base..offsets[item + 1] - base];
            *value = f(item, &mut scratch, out);
        }
    };
    if items >= PARALLEL_THRESHOLD {
        tasks.into_par_iter().for_each(task);
    } else {
        tasks.into_iter().for_each(task);
    }
}

/// The fixed layout of items' gradient entries: item i owns entries `offsets[i]..offsets[i+1]`;
/// each vertex lists its entries, as (chunk, index in the chunk), in increasing order.
///
/// A layout belongs to one topology: it is keyed on the topology version of the index it was
/// built from (see [`crate::mesh::Mesh::topology_version`]), not on counts, since a topology
/// change such as a T1 keeps the numbers of faces and vertices and rewires them.
#[derive(Clone, Debug, Default)]
pub struct Scatter {
    topology_version: u64,
    offsets: Vec<usize>,
    vertex_offsets: Vec<usize>,
    vertex_entries: Vec<(u32, u32)>,
}

impl Scatter {
    /// The layout for items whose entries go to the vertices `item_vertices(i)`, i < `items`,
    /// on the topology of version `topology_version`.
    pub fn new<'a>(
        topology_version: u64,
        vertex_count: usize,
        items: usize,
        item_vertices: impl Fn(usize) -> &'a [u32],
    ) -> Self {
        let mut offsets = Vec::with_capacity(items + 1);
        offsets.push(0);
        let mut counts = vec![0usize; vertex_count + 1];
        for i in 0..items {
            let vertices = item_vertices(i);
            vertices.iter().for_each(|&v| counts[v as usize + 1] += 1);
            offsets.push(offsets[i] + vertices.len());
        }
        for v in 0..vertex_count {
            counts[v + 1] += counts[v];
        }
        let vertex_offsets = counts.clone();
        let mut vertex_entries = vec![(0u32, 0u32); offsets[items]];
        for i in 0..items {
            let (chunk, base) = (i / CHUNK, offsets[i / CHUNK * CHUNK]);
            for (k, &v) in item_vertices(i).iter().enumerate() {
                let local = offsets[i] + k - base;
                vertex_entries[counts[v as usize]] = (chunk as u32, local as u32);
                counts[v as usize] += 1;
            }
        }
        Self {
            topology_version,
            offsets,
            vertex_offsets,
            vertex_entries,
        }
    }

    /// Whether this layout was built for the topology of version `topology_version` with
    /// `items` items over `vertices` vertices.
    pub fn fits(&self, topology_version: u64, items: usize, vertices: usize) -> bool {
        self.topology_version == topology_version
            && self.offsets.len() == items + 1
            && self.vertex_offsets.len() == vertices + 1
    }

    /// Evaluates `f(item, scratch, out)` for every item (see [`fill_chunks`]), adds every entry
    /// to `gradient` at its vertex, in item order, and returns the sum of the values in item order.
    pub fn accumulate(
        &self,
        gradient: &mut [V3],
        f: impl Fn(usize, &mut Vec<V3>, &mut [V3]) -> f64 + Sync + Send,
    ) -> f64 {
        let chunks = fill_chunks(&self.offsets, f);
        let gather = |start: usize, part: &mut [V3]| {
            for (v, g) in (start..).zip(part) {
                let list = &self.vertex_entries[self.vertex_offsets[v]..self.vertex_offsets[v + 1]];
                for &(chunk, local) in list {
                    *g += chunks[chunk as usize].entries[local as usize];
                }
            }
        };
        if gradient.len() >= PARALLEL_THRESHOLD {
            let parts = gradient.par_chunks_mut(CHUNK).enumerate();
            parts.for_each(|(k, part)| gather(k * CHUNK, part));
        } else {
            gather(0, gradient);
        }
        chunks.iter().flat_map(|c| &c.values).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout() -> (Vec<Vec<u32>>, usize) {
        // 700 items over 300 vertices, items of 3 to 6 vertices with repeats across items.
        let items = (0..700u32)
            .map(|i| (0..3 + i % 4).map(|k| (i * 7 + k * 13) % 300).collect())
            .collect();
        (items, 300)
    }

    fn contribution(i: usize, k: usize) -> V3 {
        V3::new(
            1.0 / (i + 1) as f64,
            (k as f64 + 0.1).sqrt(),
            -(i as f64).sin(),
        )
    }

    #[test]
    fn scatter_adds_in_item_order_bitwise_like_the_serial_loop_for_any_thread_count() {
        let (items, vertices) = layout();
        let scatter = Scatter::new(7, vertices, items.len(), |i| &items[i]);
        assert!(scatter.fits(7, items.len(), vertices));
        assert!(
            !scatter.fits(8, items.len(), vertices),
            "another topology, same counts"
        );
        let mut serial = vec![V3::new(0.5, 0.0, 1.0); vertices];
        let mut total = 0.0;
        for (i, item) in items.iter().enumerate() {
            total += 1.0 / (i + 3) as f64;
            for (k, &v) in item.iter().enumerate() {
                serial[v as usize] += contribution(i, k);
            }
        }
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut gradient = vec![V3::new(0.5, 0.0, 1.0); vertices];
            let value = pool.install(|| {
                scatter.accumulate(&mut gradient, |i, scratch, out| {
                    scratch.push(V3::zeros()); // scratch is the caller's to use
                    assert_eq!(out.len(), items[i].len());
                    for (k, o) in out.iter_mut().enumerate() {
                        *o = contribution(i, k);
                    }
                    1.0 / (i + 3) as f64
                })
            });
            assert_eq!(value.to_bits(), total.to_bits());
            assert_eq!(gradient, serial, "{threads} threads");
        }
    }

    #[test]
    fn ordered_sums_and_chunks_keep_item_order() {
        let f = |i: usize| ((i * 37) % 101) as f64 * 1e-3 + 1.0 / (i + 1) as f64;
        let serial: f64 = (0..1000).map(f).sum();
        assert_eq!(sum_ordered(1000, |i, _| f(i)).to_bits(), serial.to_bits());
        let offsets: Vec<usize> = (0..=600).map(|i| i * 2).collect();
        let chunks = fill_chunks(&offsets, |i, _, out| {
            out[1] = V3::repeat(i as f64);
            i as f64
        });
        assert_eq!(chunks.len(), 600usize.div_ceil(CHUNK));
        let last = chunks.last().unwrap();
        assert_eq!(last.items.end, 600);
        assert_eq!(last.values.last(), Some(&599.0));
        assert_eq!(
            last.item_entries(&offsets, 599),
            &[V3::zeros(), V3::repeat(599.0)]
        );
    }
}
