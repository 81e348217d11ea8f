//! Helpers shared by the integration tests that drive the binary.

use std::process::Command;

/// Runs the `gearsweep` binary with `args`: (exit code, stdout, stderr).
pub fn gearsweep(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gearsweep"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `gearsweep speed-sweep --from FROM --to TO --step 10 --mesh-periods N --out OUT`
/// plus `extra`: (exit code, stdout, stderr).
#[allow(dead_code)] // not every test binary that includes this module uses it
pub fn speed_sweep(
    out: &std::path::Path,
    from: &str,
    to: &str,
    mesh_periods: &str,
    extra: &[&str],
) -> (i32, String, String) {
    let mut args = vec![
        "speed-sweep",
        "--from",
        from,
        "--to",
        to,
        "--step",
        "10",
        "--mesh-periods",
        mesh_periods,
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    gearsweep(&args)
}

/// Asserts two dynamic runs equal in every field of the record and the history,
/// serialised (so that NaN outputs compare as equal text); `what` names the pair.
#[allow(dead_code)] // not every test binary that includes this module uses it
pub fn assert_same_run(
    a: &(gearsweep::dynamics::CaseResult, Vec<gearsweep::dynamics::HistoryRow>),
    b: &(gearsweep::dynamics::CaseResult, Vec<gearsweep::dynamics::HistoryRow>),
    what: &str,
) {
    fn json<T: serde::Serialize>(v: &T) -> String {
        serde_json::to_string(v).unwrap()
    }
    assert_eq!(json(&a.0), json(&b.0), "record of {what}");
    assert_eq!(json(&a.1), json(&b.1), "history of {what}");
}
