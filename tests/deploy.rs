//! The deployment files: the Kubernetes Job is valid YAML with the fields
//! an Indexed Job needs and runs the command the Slurm array runs; the
//! Slurm scripts parse as bash and use the array index. (The Slurm farm
//! itself runs in tests/slurm/run.sh, from .ci/run.)

use std::path::Path;
use std::process::Command;

use yaml_rust2::{Yaml, YamlLoader};

fn file(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_kubernetes_job_is_an_indexed_job_running_vitrum_per_index() {
    let docs = YamlLoader::load_from_str(&file("deploy/kubernetes/render-job.yaml"))
        .expect("render-job.yaml is valid YAML");
    assert_eq!(docs.len(), 1);
    let job = &docs[0];
    assert_eq!(job["apiVersion"].as_str(), Some("batch/v1"));
    assert_eq!(job["kind"].as_str(), Some("Job"));
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"));
    let completions = spec["completions"].as_i64().expect("completions");
    assert!(completions >= 1);
    assert!(
        spec["parallelism"]
            .as_i64()
            .is_some_and(|p| p >= 1 && p <= completions)
    );
    let pod = &spec["template"]["spec"];
    assert_eq!(pod["restartPolicy"].as_str(), Some("Never"));
    let containers = pod["containers"].as_vec().expect("containers");
    assert_eq!(containers.len(), 1);
    let c = &containers[0];
    assert!(c["image"].as_str().is_some_and(|i| i.starts_with("vitrum")));
    let args: Vec<&str> = c["args"]
        .as_vec()
        .expect("args")
        .iter()
        .filter_map(Yaml::as_str)
        .collect();
    let command = args.join(" ");
    for part in [
        "vitrum render",
        &format!("--turntable {completions}"),
        "--frames \"$JOB_COMPLETION_INDEX\"",
        "--progress json",
        "%04d",
    ] {
        assert!(command.contains(part), "{part:?} in {command:?}");
    }
    let mount = c["volumeMounts"][0]["mountPath"].as_str().expect("a mount");
    assert!(
        command.contains(&format!("{mount}/")),
        "{command:?} writes to {mount}"
    );
    assert!(
        pod["volumes"][0]["persistentVolumeClaim"]["claimName"]
            .as_str()
            .is_some()
    );
}

#[test]
fn the_dockerfile_builds_vitrum_and_installs_lavapipe() {
    let d = file("deploy/kubernetes/Dockerfile");
    assert!(d.contains("cargo build --release"), "{d}");
    assert!(d.contains("mesa-vulkan-drivers"), "{d}");
    assert!(d.contains("ENTRYPOINT [\"vitrum\"]"), "{d}");
}

#[test]
fn the_slurm_scripts_parse_and_take_the_array_index() {
    for script in [
        "deploy/slurm/render-array.sbatch",
        "deploy/slurm/merge.sbatch",
        "deploy/slurm/submit.sh",
        "tests/slurm/run.sh",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(script);
        let out = Command::new("bash").arg("-n").arg(&path).output().unwrap();
        assert!(
            out.status.success(),
            "{script}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            assert!(mode & 0o111 != 0, "{script} is executable");
        }
    }
    let array = file("deploy/slurm/render-array.sbatch");
    assert!(array.contains("SLURM_ARRAY_TASK_ID"));
    assert!(array.contains("--frames \"$task\"") && array.contains("--tile \"$task/$N\""));
    let submit = file("deploy/slurm/submit.sh");
    assert!(submit.contains("--dependency=\"afterok:$array\""));
}
