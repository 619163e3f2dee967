//! The Slurm array script of a planned sweep: one array task per sweep task.
//!
//! Each array task runs `trainer-cli sweep run DIR --task $SLURM_ARRAY_TASK_ID` in the project's
//! folder. Slurm signals the batch shell (`--signal=B:TERM@120`, two minutes before the time
//! limit); the script passes SIGTERM on to the trainer, which checkpoints and exits with
//! status 75, and the script then requeues its own array task (`scontrol requeue`), which
//! resumes from the checkpoint. A task preempted or requeued by an administrator gets SIGTERM
//! from Slurm directly and does the same; `--requeue` lets Slurm put it back in the queue.

use std::path::Path;

use super::SlurmConfig;

/// The exit status of a task stopped by a signal after checkpointing: run it again to resume
/// (EX_TEMPFAIL).
pub const INTERRUPTED: i32 = 75;

/// The array script for `tasks` tasks of sweep `name`, planned in `dir` (absolute), run from
/// `root` (the project folder, absolute) with the trainer `bin` (absolute).
pub fn script(
    name: &str,
    tasks: usize,
    cfg: &SlurmConfig,
    dir: &Path,
    root: &Path,
    bin: &Path,
) -> String {
    let q = |p: &Path| {
        shlex::try_quote(&p.to_string_lossy()).map_or_else(|_| String::new(), |s| s.into_owned())
    };
    let mut s = String::from("#!/bin/bash\n");
    s += &format!(
        "# The array job of sweep {name}: submit with `sbatch {}`.\n",
        q(&dir.join("sweep.sbatch"))
    );
    s += "# Written by `trainer-cli sweep plan`; each task is `trainer-cli sweep run DIR --task I`.\n";
    s += &format!("#SBATCH --job-name={name}\n");
    let last = tasks.saturating_sub(1);
    match cfg.max_running {
        Some(k) => s += &format!("#SBATCH --array=0-{last}%{k}\n"),
        None => s += &format!("#SBATCH --array=0-{last}\n"),
    }
    s += &format!("#SBATCH --cpus-per-task={}\n", cfg.cpus);
    s += &format!("#SBATCH --time={}\n", cfg.time);
    s += &format!("#SBATCH --mem={}\n", cfg.mem);
    if let Some(p) = &cfg.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(a) = &cfg.account {
        s += &format!("#SBATCH --account={a}\n");
    }
    s += "#SBATCH --requeue\n";
    s += "#SBATCH --signal=B:TERM@120\n";
    s += "#SBATCH --open-mode=append\n";
    s += &format!(
        "#SBATCH --output={}\n",
        dir.join("logs").join("task-%a.log").display()
    );
    for e in &cfg.extra {
        s += &format!("#SBATCH {e}\n");
    }
    s += &format!(
        r#"
cd {root} || exit 1
echo "== $(date -u +%FT%TZ) task $SLURM_ARRAY_TASK_ID (job ${{SLURM_ARRAY_JOB_ID}}_$SLURM_ARRAY_TASK_ID, restart ${{SLURM_RESTART_COUNT:-0}}) on $(hostname)"
{bin} sweep run {dir} --task "$SLURM_ARRAY_TASK_ID" &
child=$!
# Slurm's warning before the time limit reaches this shell only: pass it on.
trap 'kill -TERM "$child" 2>/dev/null' TERM
status=0
while true; do
  wait "$child"
  status=$?
  # `wait` returns early when a trapped signal arrives; the child is still checkpointing.
  kill -0 "$child" 2>/dev/null || break
done
if [ "$status" -eq {interrupted} ]; then
  echo "== task $SLURM_ARRAY_TASK_ID checkpointed; requeueing it"
  scontrol requeue "${{SLURM_ARRAY_JOB_ID}}_$SLURM_ARRAY_TASK_ID" || true
fi
exit "$status"
"#,
        root = q(root),
        bin = q(bin),
        dir = q(dir),
        interrupted = INTERRUPTED,
    );
    s
}
