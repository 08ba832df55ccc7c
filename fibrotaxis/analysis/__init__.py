"""What a state or a run folder measures and shows, never changing it: observables and
diagnostics of a state (`observables`, `diagnostics`), a run folder read back (`rundata`), the
paper's figures drawn from folders (`figures`) and pictures of a state (`plotting`).

It may import `problem`, `blocks`, `forms`, `meshes`, `time`'s guard thresholds and below; never
`run`, `studies` or `verification`.
"""
