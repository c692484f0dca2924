//! Forces: an energy and its gradient, accumulated over all vertices.

use nalgebra::Vector3;

use crate::compatibility::MeshShape;
use crate::error::ConfigError;
use crate::mesh::MeshIndex;
use crate::population::Population;
use crate::register::Named;
use crate::sparse_hessian::SparseHessian;

/// The geometry a force or constraint is evaluated on.
#[derive(Clone, Copy)]
pub struct Configuration<'a> {
    /// The topology, in dense index order.
    pub index: &'a MeshIndex,
    /// Vertex positions in index order.
    pub positions: &'a [Vector3<f64>],
}

/// A force derived from an energy, F = −∇E (non-conservative loads may report their work potential).
///
/// Its name (the key in `summary.json`'s `energy_terms`) is the registered one, from [`Named`].
pub trait Force: Named + Send + Sync {
    /// Reads per-cell parameters from the population; called again after topology changes.
    fn setup(&mut self, _population: &Population, _index: &MeshIndex) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Returns the energy and *adds* its gradient to `gradient` (index order).
    fn energy_and_gradient(&self, config: &Configuration, gradient: &mut [Vector3<f64>]) -> f64;

    /// The energy alone; override when it is much cheaper than the gradient.
    fn energy(&self, config: &Configuration) -> f64 {
        let mut scratch = vec![Vector3::zeros(); config.positions.len()];
        self.energy_and_gradient(config, &mut scratch)
    }

    /// Adds `scale`·∇²E at `config` to `hessian` and returns true; the default returns false
    /// (no analytic Hessian: solvers that need an assembled Hessian refuse the scene, naming
    /// this force). Implementations add the same blocks in the same order for a given topology.
    fn add_hessian(
        &self,
        _config: &Configuration,
        _scale: f64,
        _hessian: &mut SparseHessian,
    ) -> bool {
        false
    }

    /// `summary.json` entries at the final state (besides its `energy_terms` entry). Default:
    /// none.
    fn observables(&self, _config: &Configuration) -> Vec<(String, serde_json::Value)> {
        Vec::new()
    }

    /// The meshes this works on ([`MeshShape::ANY`] unless overridden); a scene pairing it
    /// with a generator of another shape is refused before anything runs.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::ANY
    }

    /// Whether this holds vertices of a plate's free boundary by handle from its first set-up
    /// (the plate edges a load or support acts on), so that a modifier removing them or taking
    /// them off the boundary would break it mid-run. Default: false. A scene pairing it with
    /// such a modifier ([`crate::modifier::Modifier::rearranges_free_boundary`]) is refused
    /// before anything runs.
    fn follows_free_boundary(&self) -> bool {
        false
    }
}
