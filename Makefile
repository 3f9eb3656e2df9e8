# orthoglide-fmi — two commands on a fresh clone:
#   make reproduce   the main job (sets up .venv, builds the FMUs, runs the paper reproduction)
#   make test        the test suite (sets up .venv, builds the FMUs, runs pytest)
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
CLI    := $(VENV)/bin/orthoglide
JOBS   ?= 2

.PHONY: all venv fmus system-deps test reproduce references clean

all: fmus

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "Python >= 3.11 is needed, found " + sys.version'
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $@

venv: $(VENV)/.installed

# the build compiles pythonfmu's loader (g++, patch, Python headers: scripts/install-system-deps.sh)
fmus: venv system-deps
	$(CLI) build --out fmus

system-deps:
	PYTHON=$(PYTHON) bash scripts/install-system-deps.sh

test: system-deps fmus
	$(PY) -m pytest -n $(JOBS) -q

# remake references/ from the pythonfmu FMUs (prints how each file moved: review it), then rebuild
# the FMUs so that they carry the new ones (FMI-LS-REF); only after a deliberate model change
references: fmus
	$(CLI) references --update --fmus fmus
	$(CLI) build --out fmus

reproduce: fmus
	$(CLI) campaign paper --out results/paper --jobs $(JOBS) --fmus fmus

clean:
	rm -rf fmus/*.fmu fmus/manifest.json fmus/native fmus/native-fmi3 results .pytest_cache
