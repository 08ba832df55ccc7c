"""What a state or a run folder measures and shows, never changing it: observables and
diagnostics of a state (`observables`, `diagnostics`), a run folder read back (`rundata`), the
numbers a figure is drawn from (`figure_data`), the paper's figures drawn from folders
(`figures`, matplotlib), pictures of a mesh and a state (`plotting`, pyvista) and what a run's
folder gets drawn (`pictures`, the one module that uses both of those).

It may import `problem`, `blocks`, `forms`, `meshes`, `time`'s guard thresholds and below; never
`run`, `studies` or `verification`.
"""
