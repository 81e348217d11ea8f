//! The population bookkeeping differential evolution and NSGA-II share: the members and
//! their evaluations, the points the last `ask` handed out (which `tell` must answer one
//! for one), the generations told, and the best member by Deb's rule.

use super::Evaluation;

/// Members (unit-cube points), their evaluations (empty before the first `tell`), the
/// points handed out and not yet told, and the number of generations told.
#[derive(Debug, Clone, Default)]
pub struct Population {
    /// The current members (unit coordinates).
    pub members: Vec<Vec<f64>>,
    /// `scores[i]` evaluates `members[i]`; empty until the first generation is told.
    pub scores: Vec<Evaluation>,
    pending: Vec<Vec<f64>>,
    generation: usize,
}

impl Population {
    /// A population of `members`, none evaluated yet.
    pub fn new(members: Vec<Vec<f64>>) -> Self {
        Population {
            members,
            ..Default::default()
        }
    }

    /// The first `ask` (nothing told yet): the members themselves, handed out. `None`
    /// once the members are evaluated, when the optimizer breeds the next generation.
    pub fn first_ask(&mut self) -> Option<Vec<Vec<f64>>> {
        self.scores.is_empty().then(|| self.hand_out(self.members.clone()))
    }

    /// Hands `points` out as the generation asked (the next `tell` answers them).
    pub fn hand_out(&mut self, points: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        self.pending = points.clone();
        points
    }

    /// The points handed out, for the `evaluations` told back (one per point, in order;
    /// panics otherwise); counts one generation.
    pub fn take_told(&mut self, evaluations: &[Evaluation]) -> Vec<Vec<f64>> {
        assert_eq!(evaluations.len(), self.pending.len(), "one evaluation per point asked");
        self.generation += 1;
        std::mem::take(&mut self.pending)
    }

    /// Generations told so far.
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// The best member and its evaluation ([`best_of`]).
    pub fn best(&self) -> Option<(&[f64], &Evaluation)> {
        best_of(&self.members, &self.scores)
    }
}

/// The best of `items` by Deb's rule ([`Evaluation::better_than`] on `evaluation(item)`):
/// the first of equals wins; `None` when `items` is empty.
pub fn best_by<T>(items: impl IntoIterator<Item = T>, evaluation: impl Fn(&T) -> &Evaluation) -> Option<T> {
    let mut best: Option<T> = None;
    for x in items {
        if best.as_ref().is_none_or(|b| evaluation(&x).better_than(evaluation(b))) {
            best = Some(x);
        }
    }
    best
}

/// The best member of a population by Deb's rule ([`Evaluation::better_than`]): the
/// first of equals wins; `None` while `scores` is empty. `members[i]` is scored by
/// `scores[i]`.
pub fn best_of<'a>(members: &'a [Vec<f64>], scores: &'a [Evaluation]) -> Option<(&'a [f64], &'a Evaluation)> {
    best_by(members.iter().zip(scores), |&(_, s)| s).map(|(m, s)| (m.as_slice(), s))
}
