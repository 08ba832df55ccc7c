"""A run from its initial state to its end, writing as it goes: the driver (`driver`), the band
that follows the droplet (`remesh`), exact checkpoints and restart (`checkpoint`), the rows
measured after every step (`record`) and the writers of the output folder (`output`).

It may import every stage below it (scene, parameters, blocks, problem, solve, time, analysis);
only `studies`, `verification` and the command line import it.
"""
