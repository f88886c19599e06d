# One job per (planner, chunk of maps), looping over the runs; every run's
# record is written atomically as it finishes, so an interrupted job resumes. A job whose runs
# are a main-study job's (the sensitivity cell at the planner's defaults) takes its records from
# that job's output, which it waits for.


rule run_job:
    input:
        same_runs_input,
    output:
        f"{OUT}/jobs/{{study}}/{{name}}/{{chunk}}.json",
    log:
        f"{LOGS}/jobs/{{study}}/{{name}}/{{chunk}}.log",
    params:
        args=job_args,
        plugins=plugins_env,
        run_dir=run_dir,
    threads: 1
    resources:
        mem_mb=2000,
    shell:
        "RP2B_PLUGINS={params.plugins} OMP_NUM_THREADS=1 python -m rp2b run-job {params.args} "
        "--run-dir {params.run_dir} --out {output} 2> {log}"
