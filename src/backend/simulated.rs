//! A simulated device for planning (issue 26): a backend that answers from another
//! backend (the CPU backend's f64 solvers, or the kernels' CPU twins: the GPU's f32
//! arithmetic) but returns each submission only when a device of a stated speed would
//! have, so that the lockstep batch, its two ping-pong halves ([`Backend::split`]) and
//! the batch sizing can be measured against a device that is not there. Like the GPU's
//! it runs a batch in lockstep ([`Backend::for_one_case`] is `None`), one submission
//! per Newton iteration ([`Backend::evaluate`]).
//!
//! The device's timeline, per submission that arrives at t:
//! - its F Reynolds fields (the mesh contact is folded in, as in docs/PERFORMANCE.md's
//!   estimate) run on the device's one compute queue, shared by the device's split
//!   backends: from max(t, the end of the queue's previous submission) for
//!   F / `fields_per_s` seconds;
//! - its answers are back `latency` after that (the round trip: submission,
//!   synchronisation, read-back), a latency that overlaps the other submissions in
//!   flight, as a real queue's does;
//! - the wrapped backend computes the answers on the calling thread meanwhile; the
//!   call returns when both are done. The answers cost host CPU that a device would
//!   not, and a device faster than the wrapped backend on this host cannot be
//!   simulated: such submissions are counted ([`SimulatedTimings::overruns`]), the
//!   answers' own time is reported ([`SimulatedTimings::inner_s`]), and the thread's
//!   sleep may return late by the OS timer's slack ([`SimulatedTimings::late_s`],
//!   ≈ 50–100 µs on Linux).

use super::{Backend, BearingAnswer, BearingQuery, MeshAnswer, MeshQuery};
use crate::bearing::{Bearing, BearingError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// One submission as the simulated device served it ([`SimulatedDevice::record`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulatedSubmission {
    /// Which backend of the device submitted it (0 the first, 1 its first split, …).
    pub executor: usize,
    /// Its Reynolds fields.
    pub fields: usize,
    /// When it was submitted (the call began).
    pub start: Instant,
    /// When its fields' compute began and ended on the device's queue.
    pub compute: (Instant, Instant),
    /// When the call returned with its answers.
    pub end: Instant,
}

/// Times of a simulated device's backend since its creation (s) and counts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SimulatedTimings {
    /// Submissions.
    pub submissions: u64,
    /// Reynolds fields submitted.
    pub fields: u64,
    /// Time inside the submissions (the host's wait for the device, the wrapped
    /// backend's computation of the answers included).
    pub run_s: f64,
    /// Of which the wrapped backend's computation of the answers (host CPU).
    pub inner_s: f64,
    /// Of which the sleep's lateness past the simulated return (OS timer slack).
    pub late_s: f64,
    /// Submissions that took the wrapped backend longer than the simulated device
    /// (returned at the backend's pace: the device simulated is slower than stated).
    pub overruns: u64,
}

/// What the backends split from one simulated device share: its compute queue, the
/// log and the totals.
#[derive(Debug, Default)]
struct Device {
    /// End of the compute of the queue's last submission.
    busy_until: Option<Instant>,
    /// Backends on the device so far.
    executors: usize,
    /// The submissions of all its backends, when recording.
    log: Option<Vec<SimulatedSubmission>>,
    /// The times of all its backends.
    total: SimulatedTimings,
}

/// A backend that answers from `inner` at a simulated device's pace (see the module
/// doc for its timeline).
pub struct SimulatedDevice {
    inner: Box<dyn Backend>,
    latency: Duration,
    fields_per_s: f64,
    device: Arc<Mutex<Device>>,
    id: usize,
    /// Times and counts since creation.
    pub timings: SimulatedTimings,
}

impl SimulatedDevice {
    /// `inner` at the pace of a device of `latency` per submission and `fields_per_s`
    /// Reynolds fields per second (> 0; `f64::INFINITY`: no compute time).
    pub fn new(inner: Box<dyn Backend>, latency: Duration, fields_per_s: f64) -> Self {
        debug_assert!(fields_per_s > 0.0, "fields per second must be > 0");
        SimulatedDevice {
            inner,
            latency,
            fields_per_s,
            device: Arc::new(Mutex::new(Device {
                executors: 1,
                ..Device::default()
            })),
            id: 0,
            timings: SimulatedTimings::default(),
        }
    }

    fn device(&self) -> MutexGuard<'_, Device> {
        self.device.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Starts (true, clearing it) or stops keeping the log of every submission of the
    /// device, its split backends' included.
    pub fn record(&mut self, on: bool) {
        self.device().log = on.then(Vec::new);
    }

    /// The submissions kept since [`SimulatedDevice::record`], in arrival order.
    pub fn submissions(&self) -> Vec<SimulatedSubmission> {
        self.device().log.clone().unwrap_or_default()
    }

    /// The times and counts of every backend of the device (this one and those split
    /// from it, the dropped ones included) since their creation.
    pub fn device_timings(&self) -> SimulatedTimings {
        self.device().total
    }

    /// Latency per submission and Reynolds fields per second of the simulated device.
    pub fn speed(&self) -> (Duration, f64) {
        (self.latency, self.fields_per_s)
    }

    /// One submission of `fields` Reynolds fields: `answer` (the wrapped backend's
    /// call), then the wait until the simulated device would have returned.
    fn submit(&mut self, fields: usize, answer: impl FnOnce(&mut dyn Backend)) {
        let start = Instant::now();
        let compute = Duration::try_from_secs_f64(fields as f64 / self.fields_per_s).unwrap_or(Duration::ZERO);
        let (c0, c1) = {
            let mut d = self.device();
            let c0 = d.busy_until.map_or(start, |b| b.max(start));
            d.busy_until = Some(c0 + compute);
            (c0, c0 + compute)
        };
        let ready = c1 + self.latency;
        answer(self.inner.as_mut());
        let answered = Instant::now();
        if answered < ready {
            std::thread::sleep(ready - answered);
        }
        let end = Instant::now();
        let mut d = self.device.lock().unwrap_or_else(|p| p.into_inner());
        for t in [&mut self.timings, &mut d.total] {
            t.submissions += 1;
            t.fields += fields as u64;
            t.run_s += (end - start).as_secs_f64();
            t.inner_s += (answered - start).as_secs_f64();
            t.late_s += end.saturating_duration_since(ready.max(answered)).as_secs_f64();
            t.overruns += u64::from(answered > ready);
        }
        if let Some(log) = d.log.as_mut() {
            log.push(SimulatedSubmission {
                executor: self.id,
                fields,
                start,
                compute: (c0, c1),
                end,
            });
        }
    }
}

impl Backend for SimulatedDevice {
    fn name(&self) -> String {
        format!(
            "simulated device ({:.0} µs per submission, {:.3e} fields/s; answers from {})",
            self.latency.as_secs_f64() * 1e6,
            self.fields_per_s,
            self.inner.name()
        )
    }

    fn set_bearings(&mut self, bearings: &[Bearing]) -> Result<(), BearingError> {
        self.inner.set_bearings(bearings)
    }

    fn max_cases(&self, cfg: &crate::config::RigConfig) -> Option<usize> {
        self.inner.max_cases(cfg)
    }

    fn bearings(&mut self, slots: &[usize], queries: &[BearingQuery], out: &mut [Result<BearingAnswer, BearingError>]) {
        self.submit(queries.len(), |b| b.bearings(slots, queries, out));
    }

    fn mesh_contact(&mut self, queries: &[MeshQuery<'_>], out: &mut [MeshAnswer]) {
        self.submit(0, |b| b.mesh_contact(queries, out));
    }

    fn mesh_step(&mut self, queries: &[MeshQuery<'_>]) {
        self.inner.mesh_step(queries);
    }

    fn evaluate(
        &mut self,
        slots: &[usize],
        queries: &[BearingQuery],
        out: &mut [Result<BearingAnswer, BearingError>],
        mesh_queries: &[MeshQuery<'_>],
        mesh_out: &mut [MeshAnswer],
    ) {
        self.submit(queries.len(), |b| {
            b.evaluate(slots, queries, out, mesh_queries, mesh_out)
        });
    }

    fn failure(&self) -> Option<String> {
        self.inner.failure()
    }

    /// A backend on the same simulated device (its queue, log and totals shared),
    /// answering from the wrapped backend's split — or, for a backend that runs each
    /// case alone (the CPU backend), from its backend for one case, whose answers are
    /// those of the shared one, bit for bit ([`Backend::for_one_case`]).
    fn split(&self) -> Option<Box<dyn Backend>> {
        let inner = self.inner.split().or_else(|| self.inner.for_one_case())?;
        let id = {
            let mut d = self.device();
            d.executors += 1;
            d.executors - 1
        };
        Some(Box::new(SimulatedDevice {
            inner,
            latency: self.latency,
            fields_per_s: self.fields_per_s,
            device: self.device.clone(),
            id,
            timings: SimulatedTimings::default(),
        }))
    }
}

/// The overlap of host and device in a log of a device split in two
/// ([`SimulatedDevice::record`]): the fraction of the two backends' host time (between
/// one backend's consecutive submissions) during which the other backend waited for
/// the device (inside a submission). 0 without overlap, near 1 when each half's host
/// work runs while the other half waits; `None` unless two backends submitted (the
/// first two of the log are taken).
pub fn host_hidden_fraction(log: &[SimulatedSubmission]) -> Option<f64> {
    let first = log.first()?.executor;
    let second = log.iter().find(|s| s.executor != first)?.executor;
    let of = |e: usize| -> Vec<(Instant, Instant)> {
        log.iter()
            .filter(|s| s.executor == e)
            .map(|s| (s.start, s.end))
            .collect()
    };
    let (a, b) = (of(first), of(second));
    // (hidden, total) host time of `w`'s gaps under the waits `other`.
    let hidden = |w: &[(Instant, Instant)], other: &[(Instant, Instant)]| -> (f64, f64) {
        let (mut hidden, mut total) = (0.0, 0.0);
        for (g0, g1) in w.windows(2).map(|p| (p[0].1, p[1].0)).filter(|(g0, g1)| g1 > g0) {
            total += (g1 - g0).as_secs_f64();
            for &(w0, w1) in other.iter().filter(|(w0, w1)| *w0 < g1 && *w1 > g0) {
                hidden += (w1.min(g1) - w0.max(g0)).as_secs_f64();
            }
        }
        (hidden, total)
    };
    let (ha, ta) = hidden(&a, &b);
    let (hb, tb) = hidden(&b, &a);
    (ta + tb > 0.0).then(|| (ha + hb) / (ta + tb))
}
