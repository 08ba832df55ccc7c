# The two commands of README.md: `make run` and `make test`. Both set up what they need.
VENV ?= .venv
PY := $(VENV)/bin/python
MPIRUN := mpirun -n 2 --oversubscribe
export OMPI_ALLOW_RUN_AS_ROOT := 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM := 1
export OMPI_MCA_btl_tcp_if_include := lo
export VTK_DEFAULT_OPENGL_WINDOW := vtkEGLRenderWindow
export PYVISTA_OFF_SCREEN := true
export MPLBACKEND := Agg
OUT ?= results

.PHONY: setup run test test-slow test-parallel clean
setup: $(VENV)/.installed
$(VENV)/.installed: pyproject.toml .ci/setup
	bash .ci/setup $(VENV)

# Fig. 3 for 3 s with error-controlled steps (tol 1e-2) and eps = 40 um (Cn = 0.25), on the
# medium mesh (h = eps/3: on the coarse one the contact lines pin). Its cost and error:
# docs/studies/error-and-run-time.md.
RUN_SETTINGS := --set numerics.eps=40e-6 --set numerics.time_tolerance=1e-2 --set numerics.follow_interface=false
run: setup
	$(VENV)/bin/fibrotaxis run fig3 --resolution medium $(RUN_SETTINGS) --t-end 3 --out $(OUT)/fig3 --overwrite

test: setup
	$(PY) -m pytest -q -n 2 -m "not slow"
	$(MAKE) --no-print-directory test-parallel

test-parallel: setup
	$(MPIRUN) $(PY) -m pytest -q -p no:cacheprovider tests/parallel

test-slow: setup
	$(PY) -m pytest -q -m slow

clean:
	rm -rf $(OUT) .pytest_cache
