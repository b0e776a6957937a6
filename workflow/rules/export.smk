# On-demand exports for 3-D inspection (not part of rule all): any experiment's saved
# arrays as a VTK file ParaView opens, face fields as cell data (covder.tools.export).
#   snakemake --cores 1 results/vtk/fig06/sphere_L5.vtu


rule export_vtk:
    input:
        res("experiments/{experiment}.npz"),
    output:
        res("vtk/{experiment}.{ext}"),
    wildcard_constraints:
        experiment=r"[\w/.-]+",
        ext="vtu|vtk|xdmf",
    log:
        res("logs/export_vtk/{experiment}.{ext}.log"),
    resources:
        mem_mb=2000,
        runtime=5,
    script:
        "../scripts/export_vtk.py"
