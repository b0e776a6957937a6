# Paper vs ours (issue 6): one row per number the paper states or plots, read from every
# table of covder.tools.workflow.PRODUCTS (its own excepted); and the tables page of the
# report (make report): every table with its caption and provenance, paper vs ours first
# (covder.tools.report).


rule make_paper_table:
    input:
        tables=P.paper_table_inputs(),
        code=covder_source("covder.tools.paper_table"),
        # the paper's numbers (package data beside the module)
        paper_values=os.path.join(os.path.dirname(covder_source("covder.tools.paper_table")),
                                  "paper_values.yaml"),
    output:
        table=res("tables/paper_vs_ours.csv"),
        markdown=res("tables/paper_vs_ours.md"),
        table_provenance=res("tables/paper_vs_ours.provenance.json"),
    log:
        res("logs/make_paper_table/paper_vs_ours.log"),
    benchmark:
        res("benchmarks/make_paper_table/paper_vs_ours.tsv")
    script:
        "../scripts/make_paper_table.py"


rule report_tables:
    input:
        tables=[*P.paper_table_inputs(), res("tables/paper_vs_ours.csv")],
        code=covder_source("covder.tools.report"),
    output:
        report(res("report/tables.html"), caption="../report/tables.rst", category="Tables"),
    log:
        res("logs/report_tables/tables.log"),
    script:
        "../scripts/report_tables.py"
