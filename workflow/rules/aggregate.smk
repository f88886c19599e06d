# All run records of the experiment -> one tidy Parquet table; the suite
# definitions of the statistics -> suites.json.


rule aggregate:
    input:
        job_outputs(),
    output:
        report(f"{OUT}/runs.parquet", caption="../report/runs.rst", category="Data"),
    log:
        f"{LOGS}/aggregate.log",
    shell:
        # a damaged job output stops here with an error naming the file and how to redo it, shown
        # on the terminal as well as in the log
        "python -m rp2b aggregate {output} {input} > {log} 2>&1 || {{ cat {log} >&2; exit 1; }}"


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
