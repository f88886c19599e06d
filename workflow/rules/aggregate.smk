# All run records of the experiment -> one tidy Parquet table (with the runs a reference archive
# holds, reused.json); the suite definitions of the statistics -> suites.json.


rule aggregate:
    input:
        jobs=job_outputs(),
        plan=f"{OUT}/reused.json",
        archive=archive_inputs(),
    output:
        report(f"{OUT}/runs.parquet", caption="../report/runs.rst", category="Data"),
    log:
        f"{LOGS}/aggregate.log",
    shell:
        # a damaged job output stops here with an error naming the file and how to redo it, shown
        # on the terminal as well as in the log
        "python -m rp2b aggregate {output} {input.jobs} --plan {input.plan} > {log} 2>&1 "
        "|| {{ cat {log} >&2; exit 1; }}"


rule reuse_plan:
    # the jobs taken from the reference archive (none without one), in the experiment's order
    output:
        f"{OUT}/reused.json",
    log:
        f"{LOGS}/reuse_plan.log",
    params:
        # a changed plan (another archive, a changed planner) re-triggers the rule and what follows
        digest=reuse_digest(),
    run:
        write_reuse_plan(EXP, output[0])


rule suites:
    output:
        f"{OUT}/suites.json",
    log:
        f"{LOGS}/suites.log",
    params:
        # a changed suite definition re-triggers the rule (and what follows)
        digest=suites_digest(),
    run:
        write_suites(EXP, output[0])
