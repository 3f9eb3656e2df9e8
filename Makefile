# orthoglide-fmi — two commands on a fresh clone:
#   make reproduce   the main job (sets up .venv, builds the FMUs, runs the paper reproduction)
#   make test        the test suite (sets up .venv, builds the FMUs, runs pytest)
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
CLI    := $(VENV)/bin/orthoglide
JOBS   ?= 2
# every Python package, pinned with the sha256 of each of its files (docs/contributing.md, "The lock")
LOCK      := requirements/lock.txt
LOCK_TOOL := requirements/lock-tool.txt
LOCK_VENV := .venv-lock
COMPILE    = $(LOCK_VENV)/bin/pip-compile --quiet --generate-hashes --allow-unsafe --strip-extras \
             --no-emit-index-url --no-emit-find-links
# the check that every built-in design is what the committed one says, run after an upgrade
DESIGN_CHECK ?= tests/control/test_builtin_designs.py

.PHONY: all venv fmus system-deps test test-baseline-cpu reproduce references designs lock upgrade lock-tool docs clean

all: fmus

# exactly the lock (pip refuses a file whose sha256 it does not list, or a dependency it does not
# pin), then the project itself, built by the locked setuptools
$(VENV)/.installed: pyproject.toml $(LOCK)
	$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "Python >= 3.11 is needed, found " + sys.version'
	$(PYTHON) -m venv --clear $(VENV)
	$(PY) -m pip install --quiet --require-hashes -r $(LOCK)
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

venv: $(VENV)/.installed

# the build compiles pythonfmu's loader (g++, patch, Python headers: scripts/install-system-deps.sh)
fmus: venv system-deps
	$(CLI) build --out fmus

system-deps:
	PYTHON=$(PYTHON) bash scripts/install-system-deps.sh

test: system-deps fmus
	$(PY) -m pytest -n $(JOBS) -q

# the whole suite with numpy's SIMD dispatch cut to its X86_V2 baseline (no AVX2, FMA3 or AVX-512
# kernels: X86_V3 and X86_V4, and the AVX-512 groups, which a CPU that has them would still use)
# and OpenBLAS's kernels for Nehalem, as on an x86-64 CPU without AVX2. Both are honoured (measured
# with numpy 2.4.6 on an AVX2 CPU; tests/test_lock.py checks it): np.show_runtime() lists X86_V3 and
# X86_V4 as not_found, and numpy's and scipy's OpenBLAS name their core Nehalem instead of Haswell.
# The FMUs are rebuilt under the same restriction.
BASELINE_CPU := NPY_DISABLE_CPU_FEATURES="X86_V3 X86_V4 AVX512_ICL AVX512_SPR" OPENBLAS_CORETYPE=Nehalem
test-baseline-cpu: system-deps venv
	$(BASELINE_CPU) $(PY) -c 'import numpy; numpy.show_runtime()'
	$(BASELINE_CPU) $(CLI) build --out fmus
	$(BASELINE_CPU) $(PY) -m pytest -n $(JOBS) -q

# remake references/ from the pythonfmu FMUs (prints how each file moved: review it), then rebuild
# the FMUs so that they carry the new ones (FMI-LS-REF); only after a deliberate model change
references: fmus
	$(CLI) references --update --fmus fmus
	$(CLI) build --out fmus

# re-solve the six built-in designs (orthoglide_control/builtin_designs/), print how each coefficient,
# pole and margin moved, write them; then `make references` shows what they change in the results.
# Only on purpose (a new solver, a changed default): the build never solves a design.
designs: venv
	$(CLI) design --update-builtins

reproduce: fmus
	$(CLI) campaign paper --out results/paper --jobs $(JOBS) --fmus fmus

# the lock's generator (pip-tools), itself installed from a hashed lock
$(LOCK_VENV)/.installed: $(LOCK_TOOL)
	$(PYTHON) -m venv --clear $(LOCK_VENV)
	$(LOCK_VENV)/bin/python -m pip install --quiet --require-hashes -r $(LOCK_TOOL)
	touch $@

# re-resolve requirements/lock.txt: `make lock` keeps every pin that pyproject.toml still allows
# (after a change of pyproject.toml), `make upgrade` takes the newest release of everything. Then
# both print the pins that moved, reinstall .venv, rebuild the FMUs, run the design check and check
# the references (the differences as `orthoglide references` prints them), and exit 1 if either fails
lock: UPGRADE :=
upgrade: UPGRADE := --upgrade
lock upgrade: $(LOCK_VENV)/.installed
	cp $(LOCK) $(LOCK_VENV)/previous-lock.txt
	$(COMPILE) $(UPGRADE) --extra test --extra hosts -o $(LOCK) pyproject.toml requirements/lock.in
	$(MAKE) fmus
	@echo "== the pins that moved (requirements/lock.txt):"
	@$(PY) -c 'import sys; from orthoglide.environment import locked_versions as v, moved; \
	  print("\n".join(moved(v(sys.argv[1]), v(sys.argv[2]))) or "none")' $(LOCK_VENV)/previous-lock.txt $(LOCK)
	@status=0; \
	echo "== the design check ($(DESIGN_CHECK)):"; $(PY) -m pytest -q -n $(JOBS) $(DESIGN_CHECK) || status=1; \
	echo "== the references (orthoglide references):"; $(CLI) references --fmus fmus || status=1; \
	exit $$status

# re-resolve the lock's generator after a change of requirements/lock-tool.in
lock-tool: $(LOCK_VENV)/.installed
	$(COMPILE) -o $(LOCK_TOOL) requirements/lock-tool.in
	$(MAKE) $(LOCK_VENV)/.installed

# the documentation site: runs every example (examples/) for its figure, then Sphinx with warnings as
# errors and a check of every internal link -> build/docs/html/index.html (opens from disk)
docs: fmus
	$(PY) scripts/build_docs.py --out build/docs --run-examples --strict --fmus fmus

clean:
	rm -rf fmus/*.fmu fmus/manifest.json fmus/native fmus/native-fmi3 results .pytest_cache
