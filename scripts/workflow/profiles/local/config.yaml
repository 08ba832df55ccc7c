# A workstation: the points run side by side on its cores (each takes `ranks` of them).
cores: 2
rerun-incomplete: true
printshellcmds: true
