# Shared by every rule file: the config checks, the Plan of paths and sizes (P), the
# resource estimates (EST), the wildcard constraints and the cheap rules run locally.
# The functions are in covder.tools.workflow (tested in tests/test_workflow_helpers.py);
# import names from it, never the module: `workflow` is Snakemake's own global here.
import os

from covder.tools.workflow import (
    FLUID_CHAIN_PRIORITY,
    FLUID_SURFACES,
    OLOID_CHAIN_PRIORITY,
    VORTEX_RUNS,
    Estimates,
    Plan,
    ScanPlan,
    choice_pattern,
    covder_source,
    mesh_shapes,
    n_faces,
)
from covder.tools.workflow.checks import check_config, load_yaml
from covder.tools.workflow.scheduler import single_wakeup

# snakemake's scheduler multiplies its wake-up timers (one more per finished job) and
# spins re-evaluating the waiting jobs; one pending wake-up is enough (see the module)
single_wakeup()

# Unknown keys first, with the closest known key (the schema's own message dumps the
# whole schema); then types, ranges and defaults; then the cross-key checks.
check_config(config, load_yaml(os.path.join(workflow.basedir, "config", "schemas",
                                             "config.schema.yaml")))

P = Plan(config)
EST = Estimates(P)
# a path under the results folder (config `results`): res("tables/fig06_transport.csv")
res = P.res
DESIGN = config["design"]
FLUIDS = config["fluids"]


wildcard_constraints:
    shape=choice_pattern(mesh_shapes()),
    level=r"\d+",
    size=r"\d+",
    n_scalar=r"\d+",
    run=choice_pattern(VORTEX_RUNS),


# Tables, figures, animations and the report page take seconds and little memory: on a
# cluster (profiles/slurm) they run on the submitting node instead of waiting in the queue.
localrules:
    all,
    make_fig03_table,
    plot_fig03_sphere_convergence,
    make_fig04_table,
    plot_fig04_ellipsoid_properties,
    plot_fig02_geodesic_parallels,
    plot_fig06_parallel_transport,
    plot_fig07_irregular_transport,
    plot_fig08_local_parameterization,
    make_fig05_table,
    make_fig11_table,
    make_fig12_table,
    plot_fig05_killing,
    plot_fig09_oloid,
    plot_fig10_symmetry,
    plot_fig11_smoothest,
    plot_fig12_sphere,
    make_fluid_steady_table,
    plot_fluid_steady_states,
    make_fig13_table,
    plot_fig13_periodic,
    animate_fig13_periodic,
    make_fluid_vortex_table,
    plot_fig14_16_vortices,
    animate_fluid_vortices,
    make_viscosity_table,
    plot_beyond_viscosity,
    make_curvature_tables,
    plot_beyond_shape_operator,
    plot_beyond_connection_laplacian,
    make_fullres_table,
    plot_fullres_transport,
    make_rough_table,
    plot_rough_meshes,
    make_open_table,
    plot_open_surfaces,
    make_invariance_table,
    plot_invariance,
    make_paper_table,
    report_tables,
    export_vtk,
