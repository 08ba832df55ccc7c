"""The paper's Newton tolerances (Appendix: per field, relative to the first iterate's
residual, or absolute; or a small Newton step), written once: the scene's numerics.newton_*
defaults and `fibrotaxis.solve.newton.NewtonOptions` both read them. Pure Python."""

NEWTON_RTOL = 1e-3
NEWTON_ATOL = 5e-6
NEWTON_STOL = 1e-3
NEWTON_MAX_IT = 25

#: the iterative linear solves' relative tolerance (GMRES with the block preconditioner),
#: never looser than Newton's own: at the paper's Newton tolerances the Newton iterations are
#: LU's, with 4x fewer GMRES iterations than at 1e-10 (docs/studies/block-preconditioning.md)
LINEAR_RTOL = 1e-6
