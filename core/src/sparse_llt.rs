//! The numeric sparse Cholesky factorisation A = L Lᵀ, sequential, shared by the Gram systems
//! ([`crate::projection`]) and plugins that factorise a matrix of their own (a preconditioner).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::SymbolicCholesky;
use faer::sparse::SparseColMatRef;
use faer::{Par, Side};

/// The values of L for the lower triangle `matrix` with `symbolic`'s structure, computed on one
/// thread (the same bits for any thread count). Fails, with faer's reason, when `matrix` is not
/// positive definite.
pub fn factorize_numeric_llt(
    symbolic: &SymbolicCholesky<usize>,
    matrix: SparseColMatRef<'_, usize, f64>,
) -> Result<Vec<f64>, String> {
    let mut factor = vec![0.0; symbolic.len_val()];
    let scratch = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
    symbolic
        .factorize_numeric_llt(
            &mut factor,
            matrix,
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut MemBuffer::new(scratch)),
            Default::default(),
        )
        .map_err(|e| format!("{e:?}"))?;
    Ok(factor)
}
