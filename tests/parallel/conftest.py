import fibrotaxis.compat  # noqa: F401  (VTK before dolfinx, see compat)
