//! Short cases on the 2-D mass-conserving film (`bearings.*.model: jfo_2d`) for the
//! tests of its batch path (tests/bearing_models.rs, tests/film2d_kernel.rs).

use gearsweep::config::{builtin, BuiltinRig, FilmModel};
use gearsweep::dynamics::CaseSpec;

/// Short cases of the paper spur rig with both shafts on the `jfo_2d` film at
/// `speeds` (rad/s): 3 mesh periods of 32 steps, the last the output window, the gauges
/// on pinion tooth 2 (in mesh in that window, as tests/gpu.rs's whole run).
pub fn cases(speeds: &[f64]) -> Vec<CaseSpec> {
    let mut c = builtin(BuiltinRig::PaperSpur);
    for b in [&mut c.bearings.pinion, &mut c.bearings.gear] {
        b.as_mut().expect("the paper rig has journal bearings").model = FilmModel::Jfo2d;
    }
    c.simulation.mesh_periods = 3;
    c.simulation.output_periods = 1;
    c.simulation.steps_per_mesh_period = 32;
    for g in &mut c.gears.gauges {
        g.tooth = 2;
    }
    c.validate().expect("a valid rig");
    let (t, s) = (c.operating.torque_n_m, c.shafts.bearing_spacing_mm);
    speeds.iter().map(|&w| CaseSpec::new(&c, w, t, s)).collect()
}
