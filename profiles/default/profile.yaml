# Default command-line options, read by snakemake >= 9.19 from profiles/default/ next to
# the Snakefile (or in the working directory). Command-line flags override them.
cores: all
printshellcmds: true
rerun-incomplete: true
keep-going: false
show-failed-logs: true
