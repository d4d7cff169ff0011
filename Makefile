# Two commands matter: `make test` and `make reports`. Each makes the virtual environment first.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: test reports bench clean distclean venv generate

venv: $(STAMP)

# The environment: every package pinned in environment.txt, and this checkout on the path (a .pth file,
# so that notebooks' kernels and tests import biped without an install step of its own).
$(STAMP): environment.txt
	@echo "making $(VENV) from environment.txt (first run only)"
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r environment.txt
	$(PY) -c "import site, pathlib; pathlib.Path(site.getsitepackages()[0], 'biped-checkout.pth').write_text('$(CURDIR)\n')"
	touch $@

test: $(STAMP)
	$(PY) -m pytest

# Regenerate biped/generated/ from the SymPy derivation (tests check it is up to date).
generate: $(STAMP)
	$(PY) -m biped.codegen

clean:
	rm -rf reports/notebooks reports/html reports/figures reports/data reports/recordings \
	       reports/results.json reports/index.html reports/bench.json reports/.build

distclean: clean
	rm -rf $(VENV)
