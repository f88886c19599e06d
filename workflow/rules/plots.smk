# Map gallery, violins, convergence, median paths, Wilcoxon bars, Page trend,
# sensitivity heatmap and bars, cold vs warm start.


rule figures:
    input:
        runs=f"{OUT}/runs.parquet",
        stats=f"{OUT}/stats",
        suites=f"{OUT}/suites.json",
    output:
        report(directory(f"{OUT}/figures"), patterns=["{name}.png"], caption="../report/figures.rst",
               category="Figures"),
    log:
        f"{LOGS}/figures.log",
    threads: 2     # two worker processes drawing (capped by --cores)
    params:
        # the planners ranked against a reference archive, drawn in every per-map figure
        highlight=highlight_arg(),
    shell:
        "python -m report figures {input.runs} {input.stats} --suites {input.suites} --out {output}{params.highlight}"
        " --jobs {threads}"
        " > {log} 2>&1"
