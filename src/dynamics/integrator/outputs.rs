//! The outputs of a case: the window's accumulators per recorded step (DTE, root
//! stress at the gauges, mesh force, films, orbits, peak pressures), the warnings and
//! the case's result.

use super::case::CaseRun;
use crate::batch::BearingAnswer;
use crate::bearing::BearingError;
use crate::dynamics::model::bearing_name;
use crate::dynamics::results::{BearingResult, CaseResult, HistoryRow};
use crate::gear::root_stress::stress_ratio;
use crate::gear::Vec12;

impl CaseRun {
    pub(super) fn record(&mut self) {
        let _clock = crate::dynamics::stage_clock::time(crate::dynamics::stage_clock::Stage::Record);
        let ym = Vec12::from_fn(|i, _| self.x[i]);
        let dte = self.v_ref.dot(&ym) * 1e6;
        self.acc.dte.push(dte);
        let z1 = self.model.rig.teeth[0] as i64;
        let cb = self.model.mesh.geometry.base_helix_angle.cos();
        let mut total = 0.0;
        // The per-step rows are kept only with a history (no allocation otherwise).
        let mut gauge_r = if self.record_history {
            vec![0.0; self.gauges.len()]
        } else {
            Vec::new()
        };
        for s in &self.slices {
            // Load of the slice (N), zero when it is open.
            let d = s.v.dot(&ym) - s.gap;
            let w = if d > 0.0 { s.stiffness * d } else { 0.0 };
            total += w;
            for (g, (tooth, j)) in self.gauges.iter().enumerate() {
                if s.index != *j || s.pair.rem_euclid(z1) != *tooth {
                    continue;
                }
                // The gauged tooth is in the zone of contact, loaded or not.
                self.acc.gauge_seen[g] = true;
                if w > 0.0 {
                    let r = stress_ratio(&self.model.mesh, &self.section, s.s, w * cb);
                    if let Some(x) = gauge_r.get_mut(g) {
                        *x = r;
                    }
                    self.acc.r_max[g] = self.acc.r_max[g].max(r);
                }
            }
        }
        self.acc.mesh_force_max = self.acc.mesh_force_max.max(total);
        self.acc.mesh_force_min = Some(self.acc.mesh_force_min.map_or(total, |m| m.min(total)));
        self.acc.contact_lost_steps += usize::from(total <= 0.0);
        let mut journals = Vec::with_capacity(if self.record_history { 8 } else { 0 });
        for b in self.model.journal_slots() {
            let c = self.model.bearings[b].clearance;
            let p = [
                self.datum_b[2 * b] + self.x[12 + 2 * b],
                self.datum_b[2 * b + 1] + self.x[13 + 2 * b],
            ];
            let e = p[0].hypot(p[1]) / c;
            self.acc.min_film[b] = self.acc.min_film[b].min(c * (1.0 - e));
            let s0 = self.stat.journals[b];
            self.acc.orbit[b] = self.acc.orbit[b].max((p[0] - s0[0]).hypot(p[1] - s0[1]));
            if self.record_history {
                journals.push(p[0] * 1e6);
                journals.push(p[1] * 1e6);
            }
        }
        if self.record_history {
            self.acc.history.push(HistoryRow {
                time_s: self.time,
                mesh_position: self.time / self.model.mesh_period(),
                dte_um: dte,
                mesh_force_n: total,
                root_stress_ratio: gauge_r,
                journals_um: journals,
            });
        }
    }

    /// Peak film pressures of the evaluation that converged the step (its journal
    /// positions are within the Newton tolerance of the step's), kept when the step lies
    /// in the window. Intermediate Newton iterates are not states of the run, so they
    /// do not count.
    pub(super) fn note_pressures(&mut self, answers: &[Result<BearingAnswer, BearingError>]) {
        if self.failed.is_some() || !self.converged || self.step < self.window_start {
            return;
        }
        for (b, a) in self.model.journal_slots().zip(answers) {
            if let Ok(a) = a {
                self.acc.max_pressure[b] = self.acc.max_pressure[b].max(a.max_pressure);
            }
        }
    }

    /// Gauges whose tooth never entered the zone of contact in the output window, one
    /// warning per tooth.
    pub(super) fn warnings(&self) -> Vec<String> {
        let c = &self.model.config;
        let z1 = self.model.rig.teeth[0];
        let mut by_tooth: Vec<(u32, Vec<&str>)> = Vec::new();
        for (g, seen) in c.gears.gauges.iter().zip(&self.acc.gauge_seen) {
            if *seen {
                continue;
            }
            match by_tooth.iter_mut().find(|(t, _)| *t == g.tooth) {
                Some((_, names)) => names.push(&g.name),
                None => by_tooth.push((g.tooth, vec![&g.name])),
            }
        }
        by_tooth
            .into_iter()
            .map(|(tooth, names)| {
                format!(
                    "gauge(s) {}: pinion tooth {tooth} did not mesh in the {}-period output window, so the dynamic coefficient is null; the tooth meshes once every {z1} mesh periods ({})",
                    names.join(", "),
                    c.simulation.output_periods,
                    crate::config::plausibility::output_window_fix(&c.simulation, z1 as usize)
                )
            })
            .chain(crate::dynamics::results::contact_loss_warning(self.contact_loss_share(), self.model.torque))
            .collect()
    }

    /// Share of the output window with zero mesh force ([`crate::dynamics::results::contact_loss_share`]).
    pub(super) fn contact_loss_share(&self) -> f64 {
        crate::dynamics::results::contact_loss_share(self.acc.contact_lost_steps, self.acc.dte.len())
    }

    pub(super) fn result(&self, wall: f64) -> CaseResult {
        let d = &self.acc.dte;
        let nd = d.len().max(1) as f64;
        let mean = d.iter().sum::<f64>() / nd;
        let rms = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / nd).sqrt();
        let (lo, hi) = d.iter().fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
        let spp = self.model.config.simulation.steps_per_mesh_period;
        let harmonics = dte_harmonics(d, spp);
        let f_static = self.model.mesh.design_force() / self.model.mesh.geometry.base_helix_angle.cos();
        let a = self.model.mesh.geometry.operating_pressure_angle;
        let dir = [a.sin(), a.cos()];
        let bearings = self
            .model
            .journal_slots()
            .map(|b| {
                let f = self.stat.bearing_forces[b];
                let mag = f[0].hypot(f[1]);
                let cosang = ((f[0] * dir[0] + f[1] * dir[1]) / mag).abs().min(1.0);
                let load = [-f[0], -f[1]];
                let att = crate::bearing::attitude_angle(self.stat.journals[b], load, self.model.bearing_speeds[b]);
                BearingResult {
                    name: bearing_name(b),
                    eccentricity_ratio: self.stat.eccentricities[b],
                    attitude_angle_deg: att.to_degrees(),
                    temperature_c: self.stat.temperatures_c[b],
                    viscosity_pa_s: self.stat.viscosities[b],
                    force_n: mag,
                    force_angle_to_base_plane_deg: cosang.acos().to_degrees(),
                    min_film_thickness_um: self.stat.min_film[b] * 1e6,
                    journal_position_um: [self.stat.journals[b][0] * 1e6, self.stat.journals[b][1] * 1e6],
                    dynamic_min_film_thickness_um: self.acc.min_film[b] * 1e6,
                    orbit_radius_um: self.acc.orbit[b] * 1e6,
                    dynamic_max_pressure_mpa: self.acc.max_pressure[b] * 1e-6,
                }
            })
            .collect();
        CaseResult {
            speed_rad_s: self.model.speed,
            torque_n_m: self.model.torque,
            spacing_mm: self.model.config.shafts.bearing_spacing_mm,
            gauges: self.model.config.gears.gauges.iter().map(|g| g.name.clone()).collect(),
            dynamic_coefficient: self
                .acc
                .r_max
                .iter()
                .zip(&self.acc.gauge_seen)
                .map(|(&r, &seen)| if seen { r } else { f64::NAN })
                .collect(),
            static_root_stress_ratio: self.static_r.clone(),
            dte_rms_um: rms,
            dte_peak_to_peak_um: if d.is_empty() { 0.0 } else { hi - lo },
            dte_mesh_harmonics_um: harmonics,
            mesh_force_factor: self.acc.mesh_force_max / f_static,
            min_mesh_force_n: self.acc.mesh_force_min.unwrap_or(f64::NAN),
            contact_loss_share: self.contact_loss_share(),
            bearings,
            newton_iterations_mean: self.acc.newton_total as f64 / self.acc.steps.max(1) as f64,
            newton_iterations_max: self.acc.newton_max,
            thermal_iterations: self.stat.thermal_iterations,
            centre_distance_change_um: self.stat.centre_distance_change * 1e6,
            steps: self.acc.steps,
            halvings: self.acc.halvings,
            wall_time_s: wall,
            status: "ok".into(),
            warnings: self.warnings(),
            infrastructure_failure: false,
        }
    }
}

/// Amplitudes of mesh harmonics 1–3 of a signal sampled `per_period` times per mesh period.
pub(super) fn dte_harmonics(x: &[f64], per_period: usize) -> [f64; 3] {
    let n = x.len();
    let mut out = [0.0; 3];
    if n == 0 {
        return out;
    }
    let periods = (n / per_period).max(1);
    let m = periods * per_period.min(n);
    for (h, o) in out.iter_mut().enumerate() {
        let w = 2.0 * std::f64::consts::PI * ((h + 1) * periods) as f64 / m as f64;
        let (mut c, mut s) = (0.0, 0.0);
        for (i, v) in x.iter().take(m).enumerate() {
            c += v * (w * i as f64).cos();
            s += v * (w * i as f64).sin();
        }
        *o = 2.0 * (c * c + s * s).sqrt() / m as f64;
    }
    out
}
