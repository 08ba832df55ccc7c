"""Time integration: generalized-α (`genalpha`), the time loop at fixed or error-controlled
steps with retry on failure (`stepping`), steady states by load continuation (`steady`), and the
guards on an attempted step (`guards`: det F, the phase field's range).

It transforms a residual and drives a solver: it may import `solve`, the mesh tags and the
kinematics of `forms`, never `problem`'s scenes, `analysis`, `run` or anything above them.
"""
