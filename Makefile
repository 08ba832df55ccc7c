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

# Fig. 3. Until the error-controlled stepping lands, a fixed 5 ms step (200x the paper's,
# damped by rho_inf = 0.5; 1 ms gives the same x_c(t) to 0.1 um) and eps = 40 um (Cn = 0.25)
# keep it to minutes. The medium mesh (h = eps/3): on the coarse one (eps/2) the contact lines
# pin and the droplet stops within 0.5 s, so its velocity would not be a measurement.
RUN_SETTINGS := --set numerics.eps=40e-6 --set numerics.dt=5e-3 --set outputs.every=20
run: setup
	$(VENV)/bin/fibrotaxis run fig3 --resolution medium $(RUN_SETTINGS) --t-end 0.6 --out $(OUT)/fig3

test: setup
	$(PY) -m pytest -q -n 2 -m "not slow"
	$(MAKE) --no-print-directory test-parallel

test-parallel: setup
	$(MPIRUN) $(PY) -m pytest -q -p no:cacheprovider tests/parallel

test-slow: setup
	$(PY) -m pytest -q -m slow

clean:
	rm -rf $(OUT) .pytest_cache
