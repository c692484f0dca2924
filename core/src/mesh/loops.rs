//! Small operations on cyclic vertex loops (a face's vertices in order).

use super::handles::VertexHandle;

/// Whether `v` comes right after `u` in the cyclic loop.
pub(crate) fn follows(loop_: &[VertexHandle], u: VertexHandle, v: VertexHandle) -> bool {
    loop_
        .iter()
        .position(|&x| x == u)
        .is_some_and(|i| loop_[(i + 1) % loop_.len()] == v)
}

/// The vertex right after `u` in the cyclic loop (`u` must be in it).
pub(crate) fn after(loop_: &[VertexHandle], u: VertexHandle) -> VertexHandle {
    let i = loop_.iter().position(|&x| x == u).expect("vertex in loop");
    loop_[(i + 1) % loop_.len()]
}

/// Inserts `new` between the consecutive vertices `u` and `v` (in either order).
pub(crate) fn insert_between(
    loop_: &mut Vec<VertexHandle>,
    u: VertexHandle,
    v: VertexHandle,
    new: VertexHandle,
) {
    let n = loop_.len();
    let i = (0..n)
        .find(|&i| {
            let (x, y) = (loop_[i], loop_[(i + 1) % n]);
            (x == u && y == v) || (x == v && y == u)
        })
        .expect("the two vertices are consecutive in the loop");
    loop_.insert(i + 1, new);
}
