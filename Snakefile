# covder: rebuilds Figures 2-16 of Azencot et al. 2015 (Sections 2.3, 3.5, 4.2-4.4, 5.2, 5.3).
#   snakemake --cores all                              # the full paper (profiles/default)
#   snakemake --cores 2 --configfile config/smoke.yaml # CI-sized, into results/smoke/
# 9.19: first release reading profiles/default/profile.yaml.
from snakemake.utils import min_version

min_version("9.19")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/meshes.smk"
include: "workflow/rules/bases.smk"
include: "workflow/rules/convergence.smk"
include: "workflow/rules/transport.smk"
include: "workflow/rules/design.smk"
include: "workflow/rules/fluids.smk"
include: "workflow/rules/curvature.smk"
include: "workflow/rules/fullres.smk"
include: "workflow/rules/rough.smk"
include: "workflow/rules/open.smk"
include: "workflow/rules/invariance.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/views.smk"
include: "workflow/rules/export.smk"
include: "workflow/rules/scans.smk"


# Every product (covder.tools.workflow.PRODUCTS, with each table's provenance sidecar).
rule all:
    default_target: True
    input:
        P.targets(),
