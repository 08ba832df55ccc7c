"""Studies made of many runs: a scene's sweep grid as runs in their own folders, run by
Snakemake and gathered into one CSV (`sweep`), and what the figure scripts share (`reproduce`:
their options, `--quick`, the paper's numbers, the plan of runs behind a figure).

It drives `run` and reads folders with `analysis`; only the scripts and the command line
import it.
"""
