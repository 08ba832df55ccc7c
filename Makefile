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

run: setup
	$(VENV)/bin/fibrotaxis params fig3
	$(VENV)/bin/fibrotaxis mesh fig3 --resolution coarse --out $(OUT)/fig3-mesh

test: setup
	$(PY) -m pytest -q -n 2 -m "not slow"
	$(MAKE) --no-print-directory test-parallel

test-parallel: setup
	$(MPIRUN) $(PY) -m pytest -q -p no:cacheprovider tests/parallel

test-slow: setup
	$(PY) -m pytest -q -m slow

clean:
	rm -rf $(OUT) .pytest_cache
