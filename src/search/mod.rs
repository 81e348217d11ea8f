//! The search core shared by `gearsweep calibrate` (and, later, `gearsweep optimize`):
//! a design space mapped onto the unit cube, a seeded deterministic population-based
//! optimizer with an ask/tell interface, and a resumable candidate log.
//!
//! The caller owns evaluation: `ask` hands out one generation of points, the caller
//! evaluates the whole generation as one batch of the lockstep engine (every candidate ×
//! operating point × speed is one case of `dynamics::run_batch`), then `tell`s the
//! results back. Nothing here knows about gears.
//!
//! The optimizer is differential evolution (Storn & Price 1997, DE/rand/1/bin, with
//! Deb's feasibility rules for constraints, 2000). Written here, not taken from a crate:
//! the maintained Rust CMA-ES (`cmaes` 0.2.2) drives its own objective closure with no
//! ask/tell, evaluates candidates one by one, and pins nalgebra 0.33 (a second nalgebra
//! beside our 0.35); DE/rand/1/bin is some thirty lines.

mod error;
pub mod log;
pub mod nsga2;
pub mod population;
pub mod result_dir;
pub mod rng;
pub mod spec_diff;

pub use error::SearchError;
pub use log::{CandidateLog, LoggedCandidate};
pub use nsga2::{Nsga2, Nsga2Settings};
pub use population::{best_by, best_of, Population};
pub use rng::{latin_hypercube, Rng};

/// One design variable. Continuous variables map [0, 1] linearly or logarithmically onto
/// their bounds; integer and choice variables round.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Variable {
    /// A real value in [min, max].
    Continuous {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
        /// Logarithmic scale (min > 0).
        log: bool,
    },
    /// A whole number in [min, max].
    Integer {
        /// Lower bound.
        min: i64,
        /// Upper bound.
        max: i64,
    },
    /// One of `n` choices (index 0..n).
    Choice {
        /// Number of choices.
        n: usize,
    },
}

impl Variable {
    /// The value at unit coordinate `u` ∈ [0, 1] (clamped).
    pub fn decode(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match *self {
            Variable::Continuous { min, max, log } => {
                if log {
                    (min.ln() + u * (max.ln() - min.ln())).exp()
                } else {
                    min + u * (max - min)
                }
            }
            Variable::Integer { min, max } => (min as f64 + u * (max - min) as f64).round(),
            Variable::Choice { n } => (u * n as f64).floor().min(n.saturating_sub(1) as f64),
        }
    }

    /// The unit coordinate of value `x` (inverse of `decode` for continuous variables).
    pub fn encode(&self, x: f64) -> f64 {
        let u = match *self {
            Variable::Continuous { min, max, log } => {
                if log {
                    (x.ln() - min.ln()) / (max.ln() - min.ln())
                } else {
                    (x - min) / (max - min)
                }
            }
            Variable::Integer { min, max } => (x - min as f64) / ((max - min) as f64).max(1.0),
            Variable::Choice { n } => (x + 0.5) / n as f64,
        };
        u.clamp(0.0, 1.0)
    }
}

/// A design space: named variables.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Space {
    /// (name, variable) in order.
    pub variables: Vec<(String, Variable)>,
}

impl Space {
    /// Dimension.
    pub fn dim(&self) -> usize {
        self.variables.len()
    }
    /// Values of a unit-cube point.
    pub fn decode(&self, u: &[f64]) -> Vec<f64> {
        self.variables.iter().zip(u).map(|((_, v), &u)| v.decode(u)).collect()
    }
    /// Unit-cube point of values.
    pub fn encode(&self, x: &[f64]) -> Vec<f64> {
        self.variables.iter().zip(x).map(|((_, v), &x)| v.encode(x)).collect()
    }
}

/// What a caller tells back for one candidate. Lower is better for every objective; a
/// candidate with `violation` > 0 breaks a constraint (or failed: `f64::INFINITY`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    /// Objectives (minimised). Differential evolution ranks by the first; NSGA-II
    /// ([`nsga2`]) ranks the vector. A non-finite value is written as JSON `null` and
    /// read back as +∞ (so a logged failed candidate resumes as failed).
    #[serde(with = "crate::result_dir::json_f64::infs")]
    pub objectives: Vec<f64>,
    /// Sum of constraint violations (0 = feasible); `null` in JSON reads as +∞.
    #[serde(with = "crate::result_dir::json_f64::inf")]
    pub violation: f64,
}

impl Evaluation {
    /// A feasible single-objective evaluation.
    pub fn single(f: f64) -> Self {
        Evaluation {
            objectives: vec![f],
            violation: 0.0,
        }
    }
    /// A failed candidate: worse than any evaluated one.
    pub fn failed() -> Self {
        Evaluation {
            objectives: vec![f64::INFINITY],
            violation: f64::INFINITY,
        }
    }
    /// Deb's rule: feasible beats infeasible, smaller violation beats larger, then the
    /// first objective (NaN counts as +∞).
    pub fn better_than(&self, other: &Evaluation) -> bool {
        let key = |e: &Evaluation| {
            let f = e.objectives.first().copied().unwrap_or(f64::INFINITY);
            (
                if e.violation.is_nan() {
                    f64::INFINITY
                } else {
                    e.violation
                },
                if f.is_nan() { f64::INFINITY } else { f },
            )
        };
        let (a, b) = (key(self), key(other));
        a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
    }
}

/// An ask/tell optimizer over the unit cube. `ask` returns the next generation (unit
/// coordinates); `tell` takes one evaluation per point asked, in order.
pub trait Optimizer {
    /// Next generation's points.
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// Results of the last `ask`.
    fn tell(&mut self, evaluations: Vec<Evaluation>);
    /// Best point and evaluation so far.
    fn best(&self) -> Option<(&[f64], &Evaluation)>;
    /// Generations told so far.
    fn generation(&self) -> usize;
    /// Points per `ask` (the population the optimizer actually uses, which may be
    /// rounded up from its settings).
    fn generation_size(&self) -> usize;
}

/// Settings of differential evolution.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DeSettings {
    /// Population size (≥ 4).
    pub population: usize,
    /// Differential weight F (0.5–0.8 usual).
    pub weight: f64,
    /// Crossover probability CR.
    pub crossover: f64,
    /// Seed.
    pub seed: u64,
}

impl Default for DeSettings {
    fn default() -> Self {
        DeSettings {
            population: 16,
            weight: 0.7,
            crossover: 0.9,
            seed: 1,
        }
    }
}

/// DE/rand/1/bin on the unit cube. The first `ask` returns the initial population
/// (Latin hypercube, or the points given to `with_initial`); each later `ask` returns
/// one trial per member; `tell` keeps a trial where it is at least as good.
#[derive(Debug, Clone)]
pub struct DifferentialEvolution {
    settings: DeSettings,
    dim: usize,
    rng: Rng,
    pop: Population,
}

impl DifferentialEvolution {
    /// A new optimizer of dimension `dim`.
    pub fn new(dim: usize, settings: DeSettings) -> Self {
        let mut rng = Rng::new(settings.seed);
        let n = settings.population.max(4);
        let members = latin_hypercube(dim, n, &mut rng);
        DifferentialEvolution {
            settings: DeSettings {
                population: n,
                ..settings
            },
            dim,
            rng,
            pop: Population::new(members),
        }
    }

    /// A new optimizer whose initial population is `points` (unit coordinates), e.g. the
    /// best of a cheaper earlier stage.
    pub fn with_initial(dim: usize, settings: DeSettings, points: Vec<Vec<f64>>) -> Self {
        let mut de = DifferentialEvolution::new(
            dim,
            DeSettings {
                population: points.len(),
                ..settings
            },
        );
        de.pop = Population::new(points);
        de
    }

    /// Current population and its evaluations (empty before the first `tell`).
    pub fn population(&self) -> (&[Vec<f64>], &[Evaluation]) {
        (&self.pop.members, &self.pop.scores)
    }
}

impl Optimizer for DifferentialEvolution {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(first) = self.pop.first_ask() {
            return first;
        }
        let members = &self.pop.members;
        let n = members.len();
        let (f, cr) = (self.settings.weight, self.settings.crossover);
        let mut trials = Vec::with_capacity(n);
        for i in 0..n {
            let pick = |exclude: &[usize], rng: &mut Rng| loop {
                let j = rng.index(n);
                if !exclude.contains(&j) {
                    return j;
                }
            };
            let a = pick(&[i], &mut self.rng);
            let b = pick(&[i, a], &mut self.rng);
            let c = pick(&[i, a, b], &mut self.rng);
            let forced = self.rng.index(self.dim.max(1));
            let x = &members[i];
            let t: Vec<f64> = (0..self.dim)
                .map(|d| {
                    if d == forced || self.rng.uniform() < cr {
                        let v = members[a][d] + f * (members[b][d] - members[c][d]);
                        // Bounce back into the cube between the parent and the bound.
                        if v < 0.0 {
                            x[d] * self.rng.uniform()
                        } else if v > 1.0 {
                            x[d] + (1.0 - x[d]) * self.rng.uniform()
                        } else {
                            v
                        }
                    } else {
                        x[d]
                    }
                })
                .collect();
            trials.push(t);
        }
        self.pop.hand_out(trials)
    }

    fn tell(&mut self, evaluations: Vec<Evaluation>) {
        let told = self.pop.take_told(&evaluations);
        let pop = &mut self.pop;
        if pop.scores.is_empty() {
            pop.members = told;
            pop.scores = evaluations;
        } else {
            for (i, (t, e)) in told.into_iter().zip(evaluations).enumerate() {
                if !pop.scores[i].better_than(&e) {
                    pop.members[i] = t;
                    pop.scores[i] = e;
                }
            }
        }
    }

    fn best(&self) -> Option<(&[f64], &Evaluation)> {
        self.pop.best()
    }

    fn generation(&self) -> usize {
        self.pop.generation()
    }
    fn generation_size(&self) -> usize {
        self.pop.members.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn de_minimises_a_shifted_sphere_deterministically() {
        // f(u) = Σ (u_d − 0.3)², minimum 0 at 0.3: DE/rand/1/bin reaches 1e-6 within
        // 60 generations of 12 in 3-D (Storn & Price's sphere test), and the same seed
        // gives the same answer bit for bit.
        let run = || {
            let mut de = DifferentialEvolution::new(
                3,
                DeSettings {
                    population: 12,
                    ..Default::default()
                },
            );
            for _ in 0..60 {
                let pts = de.ask();
                let ev = pts
                    .iter()
                    .map(|u| Evaluation::single(u.iter().map(|x| (x - 0.3).powi(2)).sum()))
                    .collect();
                de.tell(ev);
            }
            let (u, e) = de.best().unwrap();
            (u.to_vec(), e.objectives[0])
        };
        let (u, f) = run();
        assert!(f < 1e-6, "f = {f}, u = {u:?}");
        assert_eq!(run().0, u);
    }

    #[test]
    fn failed_evaluations_read_back_from_json() {
        // serde_json writes ±∞ as null: a logged failed candidate must parse again.
        let e = Evaluation::failed();
        let text = serde_json::to_string(&e).unwrap();
        assert_eq!(text, r#"{"objectives":[null],"violation":null}"#);
        assert_eq!(serde_json::from_str::<Evaluation>(&text).unwrap(), e);
    }

    #[test]
    fn variables_round_trip() {
        let v = Variable::Continuous {
            min: 1e4,
            max: 1e8,
            log: true,
        };
        assert!((v.decode(0.5) - 1e6).abs() < 1e-6);
        assert!((v.encode(1e6) - 0.5).abs() < 1e-12);
        assert_eq!(Variable::Integer { min: 2, max: 6 }.decode(0.49), 4.0);
        assert_eq!(Variable::Choice { n: 3 }.decode(1.0), 2.0);
    }
}
