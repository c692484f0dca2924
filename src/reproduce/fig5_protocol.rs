//! How a Fig. 5 shell is relaxed: `relaxed` (L-BFGS to a projected force of 1e-7, the full
//! relaxation) or `paper` (the protocol of the paper's reference implementation,
//! OrganoidChaste's `apps/src/MinimizeIcosahedralSphere.cpp` with `IcosahedralSphereConfig.txt`),
//! each with T1 transitions off or on.
//!
//! The paper's protocol: the shell starts at inner radius √(N/(π h)) / 2 with
//! h = (2/√3)^{1/3}(Γa+Γb)^{2/3} (`caspar_klug` `start_radius: "organoid_chaste"`), forward Euler
//! with dt 0.003 to t = 1.2, dt 0.2 to t = 200, then dt 0.1; from t = 200 the largest change of
//! any face area is compared at t = 1000 and then every 10⁴ time units, and the run stops once
//! it is below `AreaDifferenceCutoff` = 10⁻⁵. The app's loop runs windows while their end is at
//! most `MaxSimulationTime` = 5·10⁴, so its last window ends at t = 41000: that is our
//! `max_time`. Not reproduced: the app's small-area force damping (`SmallAreaDampingModifier`,
//! faces below area 0.04), which acts only near a collapsing face, and its random birth times
//! (no growth here). The app asks for T1 transitions through protorosettes, but constructs its
//! mesh with a cell-rearrangement threshold of −0.1: an edge is "short" when its length is
//! below the threshold, which no edge is, so its runs performed no T1 by edge length.
//! `t1: on` here uses `t1_transitions` with its defaults (threshold 0.01, both edges short).

/// The relaxation of a shell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Protocol {
    /// L-BFGS to a projected force of 1e-7 (1e-9 for the stability set).
    Relaxed,
    /// The paper's staged Euler protocol with its area-change stopping rule.
    Paper,
}

/// A protocol and whether T1 transitions run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Combination {
    /// How the shell is relaxed.
    pub protocol: Protocol,
    /// T1 transitions on.
    pub t1: bool,
}

impl Default for Combination {
    fn default() -> Self {
        Self {
            protocol: Protocol::Relaxed,
            t1: false,
        }
    }
}

impl Combination {
    /// `relaxed`, `paper`, `relaxed_t1`, `paper_t1`.
    pub fn label(self) -> String {
        let protocol = match self.protocol {
            Protocol::Relaxed => "relaxed",
            Protocol::Paper => "paper",
        };
        format!("{protocol}{}", if self.t1 { "_t1" } else { "" })
    }

    /// Extra point parameters: none for the default (so its points keep their ids).
    pub fn params(self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if self.protocol == Protocol::Paper {
            out.push(("protocol", "paper".to_owned()));
        }
        if self.t1 {
            out.push(("t1", "on".to_owned()));
        }
        out
    }

    /// The generator's extra parameters.
    pub fn generator_params(self) -> &'static str {
        match self.protocol {
            Protocol::Relaxed => "",
            Protocol::Paper => ", start_radius: \"organoid_chaste\"",
        }
    }

    /// Modifiers this combination adds (RON entries, each followed by a comma).
    pub fn modifiers(self) -> &'static str {
        if self.t1 {
            r#"(name: "t1_transitions"), "#
        } else {
            ""
        }
    }

    /// The scene's `solver` entry; `max_force`, `max_steps` are the relaxed protocol's.
    pub fn solver(self, max_force: f64, max_steps: usize) -> String {
        match self.protocol {
            Protocol::Relaxed => format!(
                r#"(name: "lbfgs", stop: (max_force: {max_force:e}, max_steps: {max_steps}))"#
            ),
            Protocol::Paper => PAPER_SOLVER.to_owned(),
        }
    }
}

/// The paper's solver and stopping rule (see the module doc).
pub const PAPER_SOLVER: &str = r#"(name: "overdamped_euler",
        params: (dt: 0.1, stages: [(dt: 0.003, until: 1.2), (dt: 0.2, until: 200.0)]),
        stop: (max_force: 1e-300, max_steps: 1000000, max_time: Some(41000.0),
               area_change: Some((cutoff: 1e-5, window_time: Some(10000.0), start_time: 200.0, first_window: Some(800.0)))))"#;

/// Every combination of the protocols and T1 settings asked for, the default first.
pub fn combinations(protocols: &[Protocol], t1: &[bool]) -> Vec<Combination> {
    let mut out = Vec::new();
    for &protocol in protocols {
        for &t1 in t1 {
            out.push(Combination { protocol, t1 });
        }
    }
    out
}
