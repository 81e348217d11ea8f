//! The cluster documentation: the job scripts that scripts/slurm-e2e.sh submits to a
//! real Slurm (and the manifest scripts/k8s-validate.sh validates) are the ones
//! docs/cluster.md shows, so the tested and the documented copies cannot drift.

use std::path::Path;

#[test]
fn documented_job_scripts_are_the_tested_files() {
    let doc = std::fs::read_to_string("docs/cluster.md").unwrap();
    for (file, fence) in [
        ("docs/cluster/gearsweep-array.sbatch", "```bash\n"),
        ("docs/cluster/gearsweep-merge.sbatch", "```bash\n"),
        ("docs/cluster/gearsweep-indexed-job.yaml", "```yaml\n"),
    ] {
        let text = std::fs::read_to_string(file).unwrap();
        let block = format!("{fence}{text}```\n");
        assert!(doc.contains(&block), "docs/cluster.md does not show {file} verbatim");
        let name = Path::new(file).file_name().unwrap().to_str().unwrap();
        assert!(
            doc.contains(&format!("(cluster/{name})")),
            "docs/cluster.md does not link {file}"
        );
    }
    // The e2e spec is the one the e2e script runs, sharded as the docs say.
    let e2e = std::fs::read_to_string("scripts/slurm-e2e.sh").unwrap();
    assert!(e2e.contains("docs/cluster/gearsweep-array.sbatch") && e2e.contains("docs/cluster/gearsweep-merge.sbatch"));
    let sweep = gearsweep::sweep::Sweep::load(Path::new("configs/sweeps/cluster-e2e.json")).unwrap();
    assert_eq!(sweep.count, 36, "scripts/slurm-e2e.sh checks 36 cases");
}
