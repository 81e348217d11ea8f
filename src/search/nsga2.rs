//! NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002) on the unit cube, for two (or more)
//! objectives, with Deb's constrained domination: a feasible point dominates an
//! infeasible one, of two infeasible points the smaller violation dominates, of two
//! feasible points Pareto domination decides. Offspring by simulated binary crossover
//! (SBX, η_c = 15) and polynomial mutation (η_m = 20, probability 1/dim), parents by
//! binary tournament on (rank, crowding distance). Same ask/tell contract as
//! [`super::DifferentialEvolution`]: the caller evaluates each generation as one batch.

use super::{latin_hypercube, Evaluation, Optimizer, Population, Rng};

/// Settings of NSGA-II.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Nsga2Settings {
    /// Population size (≥ 4; rounded up to even).
    pub population: usize,
    /// Seed.
    pub seed: u64,
    /// SBX distribution index η_c.
    pub crossover_eta: f64,
    /// Polynomial-mutation distribution index η_m.
    pub mutation_eta: f64,
}

impl Default for Nsga2Settings {
    fn default() -> Self {
        Nsga2Settings {
            population: 16,
            seed: 1,
            crossover_eta: 15.0,
            mutation_eta: 20.0,
        }
    }
}

fn clean(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x
    }
}

/// Whether `a` dominates `b` under Deb's constrained domination (all objectives
/// minimised; NaN counts as +∞).
pub fn dominates(a: &Evaluation, b: &Evaluation) -> bool {
    let (va, vb) = (clean(a.violation), clean(b.violation));
    if va > 0.0 || vb > 0.0 {
        return va < vb;
    }
    let mut strictly = false;
    for (x, y) in a.objectives.iter().zip(&b.objectives) {
        let (x, y) = (clean(*x), clean(*y));
        if x > y {
            return false;
        }
        if x < y {
            strictly = true;
        }
    }
    strictly
}

/// Fast non-dominated sorting: the rank (0 = first front) of every evaluation.
pub fn ranks(evals: &[Evaluation]) -> Vec<usize> {
    let n = evals.len();
    let mut dominated_by = vec![0usize; n];
    let mut dominating: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in 0..n {
            if i != j && dominates(&evals[i], &evals[j]) {
                dominating[i].push(j);
            } else if i != j && dominates(&evals[j], &evals[i]) {
                dominated_by[i] += 1;
            }
        }
    }
    let mut rank = vec![usize::MAX; n];
    let mut front: Vec<usize> = (0..n).filter(|&i| dominated_by[i] == 0).collect();
    let mut r = 0;
    while !front.is_empty() {
        let mut next = Vec::new();
        for &i in &front {
            rank[i] = r;
            for &j in &dominating[i] {
                dominated_by[j] -= 1;
                if dominated_by[j] == 0 {
                    next.push(j);
                }
            }
        }
        front = next;
        r += 1;
    }
    rank
}

/// The feasible non-dominated evaluations (indices), objective vectors that occur more
/// than once kept once (the first).
pub fn pareto_front(evals: &[Evaluation]) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    for i in 0..evals.len() {
        let e = &evals[i];
        if e.violation != 0.0 || e.objectives.iter().any(|x| !x.is_finite()) {
            continue;
        }
        if evals.iter().any(|o| dominates(o, e)) {
            continue;
        }
        if out.iter().any(|&j| evals[j].objectives == e.objectives) {
            continue;
        }
        out.push(i);
    }
    out
}

/// Crowding distance of the members `idx` of one front (boundary points: +∞).
fn crowding(evals: &[Evaluation], idx: &[usize]) -> Vec<f64> {
    let mut d = vec![0.0; idx.len()];
    let m = evals
        .get(idx.first().copied().unwrap_or(0))
        .map_or(0, |e| e.objectives.len());
    for k in 0..m {
        let mut order: Vec<usize> = (0..idx.len()).collect();
        let f = |i: usize| clean(evals[idx[i]].objectives[k]);
        order.sort_by(|&a, &b| f(a).total_cmp(&f(b)));
        let (lo, hi) = (f(order[0]), f(*order.last().unwrap_or(&0)));
        d[order[0]] = f64::INFINITY;
        d[*order.last().unwrap_or(&0)] = f64::INFINITY;
        let span = hi - lo;
        if !(span.is_finite() && span > 0.0) {
            continue;
        }
        for w in order.windows(3) {
            d[w[1]] += (f(w[2]) - f(w[0])) / span;
        }
    }
    d
}

/// NSGA-II on the unit cube.
#[derive(Debug, Clone)]
pub struct Nsga2 {
    settings: Nsga2Settings,
    dim: usize,
    rng: Rng,
    pop: Population,
    rank: Vec<usize>,
    crowd: Vec<f64>,
}

impl Nsga2 {
    /// A new optimizer of dimension `dim`; the initial population is a Latin hypercube
    /// (the same one differential evolution draws for this seed and size).
    pub fn new(dim: usize, settings: Nsga2Settings) -> Self {
        let n = settings.population.max(4).div_ceil(2) * 2;
        let members = latin_hypercube(dim, n, &mut Rng::new(settings.seed));
        Nsga2 {
            settings: Nsga2Settings {
                population: n,
                ..settings
            },
            dim,
            // A stream of its own, apart from the one that drew the hypercube.
            rng: Rng::new(settings.seed ^ 0x5A5A_0F0F_A5A5_F0F0),
            pop: Population::new(members),
            rank: Vec::new(),
            crowd: Vec::new(),
        }
    }

    /// Current population, its evaluations and ranks.
    pub fn population(&self) -> (&[Vec<f64>], &[Evaluation], &[usize]) {
        (&self.pop.members, &self.pop.scores, &self.rank)
    }

    fn tournament(&mut self) -> usize {
        let n = self.pop.members.len();
        let (a, b) = (self.rng.index(n), self.rng.index(n));
        let better = |x: usize, y: usize| {
            self.rank[x] < self.rank[y] || (self.rank[x] == self.rank[y] && self.crowd[x] > self.crowd[y])
        };
        if better(b, a) {
            b
        } else {
            a
        }
    }

    fn sbx(&mut self, p1: &[f64], p2: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let eta = self.settings.crossover_eta;
        let (mut c1, mut c2) = (p1.to_vec(), p2.to_vec());
        if self.rng.uniform() > 0.9 {
            return (c1, c2);
        }
        for d in 0..self.dim {
            if self.rng.uniform() > 0.5 || (p1[d] - p2[d]).abs() < 1e-14 {
                continue;
            }
            let u = self.rng.uniform();
            let beta = if u <= 0.5 {
                (2.0 * u).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 * (1.0 - u))).powf(1.0 / (eta + 1.0))
            };
            let (a, b) = (p1[d], p2[d]);
            c1[d] = (0.5 * ((1.0 + beta) * a + (1.0 - beta) * b)).clamp(0.0, 1.0);
            c2[d] = (0.5 * ((1.0 - beta) * a + (1.0 + beta) * b)).clamp(0.0, 1.0);
        }
        (c1, c2)
    }

    fn mutate(&mut self, x: &mut [f64]) {
        let eta = self.settings.mutation_eta;
        let p = 1.0 / self.dim.max(1) as f64;
        for v in x.iter_mut() {
            if self.rng.uniform() >= p {
                continue;
            }
            let u = self.rng.uniform();
            let delta = if u < 0.5 {
                (2.0 * u).powf(1.0 / (eta + 1.0)) - 1.0
            } else {
                1.0 - (2.0 * (1.0 - u)).powf(1.0 / (eta + 1.0))
            };
            *v = (*v + delta).clamp(0.0, 1.0);
        }
    }

    /// Keeps the best `n` of `pool` by (rank, crowding distance).
    fn select(&mut self, pool: Vec<Vec<f64>>, evals: Vec<Evaluation>) {
        let n = self.settings.population;
        let rank = ranks(&evals);
        let mut crowd = vec![0.0; evals.len()];
        let max_rank = rank.iter().copied().max().unwrap_or(0);
        let mut chosen: Vec<usize> = Vec::new();
        for r in 0..=max_rank {
            let front: Vec<usize> = (0..evals.len()).filter(|&i| rank[i] == r).collect();
            let cd = crowding(&evals, &front);
            for (&i, c) in front.iter().zip(&cd) {
                crowd[i] = *c;
            }
            if chosen.len() + front.len() <= n {
                chosen.extend(front);
            } else {
                let mut f = front;
                // Largest crowding first; ties by index, so the order is deterministic.
                f.sort_by(|&a, &b| crowd[b].total_cmp(&crowd[a]).then(a.cmp(&b)));
                chosen.extend(f.into_iter().take(n - chosen.len()));
            }
            if chosen.len() >= n {
                break;
            }
        }
        self.pop.members = chosen.iter().map(|&i| pool[i].clone()).collect();
        self.pop.scores = chosen.iter().map(|&i| evals[i].clone()).collect();
        self.rank = chosen.iter().map(|&i| rank[i]).collect();
        self.crowd = chosen.iter().map(|&i| crowd[i]).collect();
    }
}

impl Optimizer for Nsga2 {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(first) = self.pop.first_ask() {
            return first;
        }
        let n = self.settings.population;
        let mut kids = Vec::with_capacity(n);
        while kids.len() < n {
            let (a, b) = (self.tournament(), self.tournament());
            let (p1, p2) = (self.pop.members[a].clone(), self.pop.members[b].clone());
            let (mut c1, mut c2) = self.sbx(&p1, &p2);
            self.mutate(&mut c1);
            self.mutate(&mut c2);
            kids.push(c1);
            if kids.len() < n {
                kids.push(c2);
            }
        }
        self.pop.hand_out(kids)
    }

    fn tell(&mut self, evaluations: Vec<Evaluation>) {
        let told = self.pop.take_told(&evaluations);
        let mut pool = std::mem::take(&mut self.pop.members);
        let mut evals = std::mem::take(&mut self.pop.scores);
        pool.extend(told);
        evals.extend(evaluations);
        self.select(pool, evals);
    }

    fn best(&self) -> Option<(&[f64], &Evaluation)> {
        self.pop.best()
    }

    fn generation(&self) -> usize {
        self.pop.generation()
    }
    fn generation_size(&self) -> usize {
        self.settings.population
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nsga2_spreads_along_schaffers_front() {
        // Schaffer's problem (Deb 2002, SCH): f1 = x², f2 = (x − 2)², x ∈ [−10, 10]; the
        // Pareto set is x ∈ [0, 2]. After 30 generations of 20 every member lies in it
        // (to 0.05) and the front covers most of it (spread ≥ 1.5 of 2).
        let run = || {
            let mut o = Nsga2::new(
                1,
                Nsga2Settings {
                    population: 20,
                    ..Default::default()
                },
            );
            for _ in 0..30 {
                let pts = o.ask();
                let ev = pts
                    .iter()
                    .map(|u| {
                        let x = -10.0 + 20.0 * u[0];
                        Evaluation {
                            objectives: vec![x * x, (x - 2.0) * (x - 2.0)],
                            violation: 0.0,
                        }
                    })
                    .collect();
                o.tell(ev);
            }
            o.population()
                .0
                .iter()
                .map(|u| -10.0 + 20.0 * u[0])
                .collect::<Vec<f64>>()
        };
        let xs = run();
        assert!(xs.iter().all(|&x| (-0.05..=2.05).contains(&x)), "{xs:?}");
        let spread = xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread >= 1.5, "spread {spread}");
        assert_eq!(run(), xs);
    }

    #[test]
    fn constrained_domination_puts_feasible_first() {
        let f = |a: f64, b: f64, v: f64| Evaluation {
            objectives: vec![a, b],
            violation: v,
        };
        assert!(dominates(&f(9.0, 9.0, 0.0), &f(0.0, 0.0, 0.1)));
        assert!(dominates(&f(9.0, 9.0, 0.1), &f(0.0, 0.0, 0.2)));
        assert!(dominates(&f(1.0, 1.0, 0.0), &f(1.0, 2.0, 0.0)));
        assert!(!dominates(&f(1.0, 2.0, 0.0), &f(2.0, 1.0, 0.0)));
        let e = vec![f(1.0, 2.0, 0.0), f(2.0, 1.0, 0.0), f(2.0, 2.0, 0.0), f(0.0, 0.0, 1.0)];
        assert_eq!(ranks(&e), vec![0, 0, 1, 2]);
        assert_eq!(pareto_front(&e), vec![0, 1]);
    }
}
