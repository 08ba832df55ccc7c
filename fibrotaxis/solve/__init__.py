"""The nonlinear and linear solvers: Newton on PETSc SNES, its tolerances, the fieldsplit
options and the Schur-complement preconditioner, and one linear solve. Knows nothing of
physics: it sees a residual, a Jacobian and the named blocks of a mixed space.

It imports only `compat`; every other stage may import it.
"""
