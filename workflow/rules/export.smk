# On-demand exports for 3-D inspection (not part of rule all): any experiment's saved
# arrays as a VTK file ParaView opens, face fields as cell data (covder.export).
#   snakemake --cores 1 results/vtk/fig06/sphere_L5.vtu


rule export_vtk:
    input:
        "results/experiments/{experiment}.npz",
    output:
        "results/vtk/{experiment}.{ext}",
    wildcard_constraints:
        experiment=r"[\w/.-]+",
        ext="vtu|vtk|xdmf",
    log:
        "results/logs/export_vtk/{experiment}.{ext}.log",
    resources:
        mem_mb=2000,
        runtime=5,
    script:
        "../scripts/export_vtk.py"
