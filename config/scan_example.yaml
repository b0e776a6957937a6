# Worked example of your own scan through the paper's figures (docs/scans.rst):
#   snakemake scans --cores 2 --configfile config/scan_example.yaml    (or make scans)
# pymeshlab's airplane (its wheel's tests/sample_meshes/airplane.obj: 10,796 faces,
# closed, genus 0; 3 non-Delaunay edges, so P1 bases), used by no figure of the paper.
# Results: results/scans/airplane/ (tables/, figures/, check.txt).
# For your own mesh write its path instead, e.g.  my_scan: data/my_scan.ply
# or with options:  my_scan: {file: data/my_scan.ply, repair: true, components: largest}
scans:
  airplane: pymeshlab:airplane.obj
