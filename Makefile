# Two commands matter: `make test` (the fast tier; `make test-all`: every test) and `make reports`. Each makes the
# virtual environment first.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# One BLAS/OpenMP thread in every process (tests, notebooks, their workers): a multithreaded BLAS sums in an
# order that depends on the core count, and the SLSQP and IPOPT searches amplify that last bit into another
# iterate, so the numbers would depend on the machine. Parallel work is spread over processes instead.
export OMP_NUM_THREADS := 1
export OPENBLAS_NUM_THREADS := 1
export MKL_NUM_THREADS := 1

.PHONY: test test-all reports bench clean distclean venv generate schematic lab

venv: $(STAMP)

# The environment: every package pinned in environment.txt, and this checkout on the path (a .pth file,
# so that notebooks' kernels and tests import biped without an install step of its own).
$(STAMP): environment.txt
	@echo "making $(VENV) from environment.txt (first run only)"
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r environment.txt
	$(PY) -c "import site, pathlib; pathlib.Path(site.getsitepackages()[0], 'biped-checkout.pth').write_text('$(CURDIR)\n')"
	touch $@

# The tests in two tiers (tests/tiers.py): `make test` the fast one, the unit and property tests and one small notebook
# run; `make test-all` every test, with the smoke build of every notebook run spread across the cores (CI runs it).
test: $(STAMP)
	$(PY) -m pytest -m "not slow"

test-all: $(STAMP)
	$(PY) -m pytest

# Regenerate biped/model/generated/ from the SymPy derivation (tests check it is up to date).
generate: $(STAMP)
	$(PY) -m biped.model.codegen

# The README's labelled schematic of the robot, docs/schematic.png and .svg, drawn from Parameters'
# defaults (tests/test_schematic.py checks the committed files are what this draws).
schematic: $(STAMP)
	$(PY) -m biped.reports.schematic docs

# --- reports ----------------------------------------------------------------------------------------
# One papermill run per file notebooks/runs/<notebook>/<run>.yaml (the run's name is the file's name, the
# file gives `config` and the parameters it changes). `tools/run_notebook.py check` first stops the build
# on a bad run file or a run name used twice, and removes what a deleted run file's run had made. Each
# executed notebook depends on its notebook, its run file, the biped modules the notebook imports (with
# what they import: reports/.build/deps.mk, made by tools/notebook_deps.py) and the environment, so a
# second `make reports` runs nothing and editing one module reruns only the notebooks that use it.
# tools/run_notebook.py stages a run's products and moves them into reports/ as a set when every cell has
# run; tools/book.py makes the book a reader sees (Sphinx), with math typeset by the MathJax copy in
# reports/mathjax/ (from the jupyter-server-mathjax package), so the reports read offline.
export PYTHONHASHSEED := 0
export MPLBACKEND := Agg
REPORTS := reports
BUILD := $(REPORTS)/.build
TOOLS := tools/run_notebook.py matplotlibrc
RUN_FILES := $(sort $(wildcard notebooks/runs/*/*.yaml))
# The longest notebooks' runs first, so that `make -j` does not end on one long run while the other cores
# idle (durations: tools/report_timings.py reports); notebooks not named here come after, in order.
LONGEST_FIRST := 08_safe_jump 10_h1_jump 05_jump_map 09_optimal_jump 01_derivation 06_obstacle_jump 07_dynamics 03_flight_and_jump
ORDERED_RUN_FILES := $(foreach nb,$(LONGEST_FIRST),$(filter notebooks/runs/$(nb)/%,$(RUN_FILES)))
ORDERED_RUN_FILES += $(filter-out $(ORDERED_RUN_FILES),$(RUN_FILES))
RUN_NAMES := $(basename $(notdir $(ORDERED_RUN_FILES)))
EXECUTED := $(RUN_NAMES:%=$(REPORTS)/notebooks/%.ipynb)
MATHJAX := $(REPORTS)/mathjax/MathJax.js

ifneq ($(filter reports-build $(REPORTS)/%,$(MAKECMDGOALS)),)
-include $(BUILD)/deps.mk
endif

# every module of the package, in its subpackages too
BIPED_SOURCES := $(shell find biped -name '*.py' -not -path '*/__pycache__/*')

$(BUILD)/deps.mk: tools/notebook_deps.py $(wildcard notebooks/*.ipynb) $(BIPED_SOURCES) | $(STAMP)
	@mkdir -p $(BUILD) && $(PY) tools/notebook_deps.py notebooks > $@.tmp && mv $@.tmp $@

define RUN_RULE
$(REPORTS)/notebooks/$(basename $(notdir $(1))).ipynb: notebooks/$(notdir $(patsubst %/,%,$(dir $(1)))).ipynb $(1) $$(DEPS_$(notdir $(patsubst %/,%,$(dir $(1))))) $(TOOLS) $(STAMP)
	@$(PY) tools/run_notebook.py run $$< $(1) $(REPORTS)
endef
# (made only in the inner make, after `tools/run_notebook.py check` has vetted every name under notebooks/runs/:
# a name make cannot split or read, such as 'my run.yaml', stops the build there with one line)
ifneq ($(filter reports-build $(REPORTS)/%,$(MAKECMDGOALS)),)
$(foreach run,$(RUN_FILES),$(eval $(call RUN_RULE,$(run))))
endif

# Notebook 9's comparison reads notebook 8's records (reports/runs/safe_jump*.json, the farthest that passes every
# check): it runs after notebook 8's runs, and again when they change.
$(REPORTS)/notebooks/optimal_jump.ipynb: $(filter $(REPORTS)/notebooks/safe_jump%.ipynb,$(EXECUTED))

# MathJax 2.7 as the jupyter-server-mathjax package ships it, less what TeX-AMS_CHTML does not load
$(MATHJAX): $(STAMP) tools/copy_mathjax.py
	@$(PY) tools/copy_mathjax.py $(REPORTS)/mathjax

$(REPORTS)/results.json: $(EXECUTED) $(BUILD)/runs.txt $(DEPS_index)
	@$(PY) -m biped.reports.index $(REPORTS)

# The book (tools/book.py: Sphinx, myst-nb and sphinx-book-theme, offline) in reports/book/, from the executed
# notebooks, results.json, MODEL.md and docs/; reports/index.html sends the reader to its front page. Sphinx
# rebuilds only the pages whose sources changed (tools/book.py rewrites a source only when its bytes change).
BOOK_TOOLS := tools/book.py tools/run_notebook.py book/conf.py MODEL.md $(wildcard docs/*.md docs/*.png)
$(REPORTS)/index.html: $(REPORTS)/results.json $(EXECUTED) $(BOOK_TOOLS) $(DEPS_index) | $(MATHJAX)
	@$(PY) tools/book.py $(REPORTS)

# Every core by default (the runs are independent); `make reports JOBS=1` runs them one at a time.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
reports: $(STAMP)
	@$(PY) tools/run_notebook.py check notebooks/runs $(REPORTS)
	@$(MAKE) --no-print-directory -j$(JOBS) reports-build

.PHONY: reports-build
reports-build: $(REPORTS)/index.html

clean:
	rm -rf reports/notebooks reports/html reports/figures reports/data reports/recordings reports/runs \
	       reports/results.json reports/timings.json reports/index.html reports/bench.json reports/.build \
	       reports/mathjax reports/animations reports/MODEL.md reports/book

distclean: clean
	rm -rf $(VENV)

# --- Rerun recordings -------------------------------------------------------------------------------
# `make view RUN=config1` opens reports/recordings/config1.rrd in the native viewer; `make serve` serves
# every recording with Rerun's own web viewer on 127.0.0.1 (for machines without a GPU). The rerun CLI
# has no documented environment variable for its analytics: `rerun analytics disable` is its switch
# (it writes Rerun's config file, ~/.config/rerun/analytics.json) and also silences its banner.
RERUN := $(VENV)/bin/rerun
RECORDINGS := reports/recordings
RUN ?= config1
WEB_PORT ?= 9090
GRPC_PORT ?= 9876

.PHONY: view serve lab

# `make lab`: JupyterLab from .venv on 127.0.0.1, opening notebooks/ on the project's kernel (the python3 kernel
# of .venv, which imports this checkout's biped). biped.reports.recording.show draws the Rerun viewer inline
# with the rerun-notebook package's own files, served from this machine (no internet needed).
LAB_PORT ?= 8888
lab: $(STAMP)
	$(VENV)/bin/jupyter-lab --no-browser --ServerApp.ip=127.0.0.1 --ServerApp.port=$(LAB_PORT) \
	    --ServerApp.root_dir=$(CURDIR) --LabApp.default_url=/lab/tree/notebooks \
	    --LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate --LabApp.news_url=None \
	    $(if $(filter 0,$(shell id -u)),--allow-root)

view: $(STAMP)
	@test -f $(RECORDINGS)/$(RUN).rrd || { echo "no $(RECORDINGS)/$(RUN).rrd: 'make reports' builds the recordings" \
	    "(one jump: $(PY) -m biped jump --config 1 --output $(RECORDINGS))" >&2; exit 1; }
	@$(RERUN) analytics disable >/dev/null 2>&1 || true
	$(RERUN) $(RECORDINGS)/$(RUN).rrd

serve: $(STAMP)
	@ls $(RECORDINGS)/*.rrd >/dev/null 2>&1 || { echo "no recordings in $(RECORDINGS)/: 'make reports' builds them" >&2; exit 1; }
	@$(RERUN) analytics disable >/dev/null 2>&1 || true
	@echo "serving $(RECORDINGS)/*.rrd: open http://127.0.0.1:$(WEB_PORT)/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A$(GRPC_PORT)%2Fproxy (Ctrl-C stops)"
	$(RERUN) --serve-web --bind 127.0.0.1 --port $(GRPC_PORT) --web-viewer-port $(WEB_PORT) $(RECORDINGS)/*.rrd

# --- Speed ------------------------------------------------------------------------------------------
# `make bench`: the batched engine against the single-jump path and scipy's solve_ivp (RK45, DOP853) on
# the same jumps, in one process (bench/run.py); prints the table and writes reports/bench.json.
bench: $(STAMP)
	$(PY) bench/run.py
