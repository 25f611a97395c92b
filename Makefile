# Two entry points for a fresh machine: `make demo` and `make test`. Both set up the venv from the
# pinned requirements, build every FMU (skipped when up to date) and then run.
# Python 3.11 (the default), 3.12 or 3.13: `make test PYTHON=python3.12`. Each version has a venv of its own
# (.venv for 3.11, .venv-3.12, .venv-3.13), so no venv is used by an interpreter that did not make it, and
# switching versions in a working tree that others share reinstalls or breaks no one's venv.
PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3)
# pyenv installs several versions but its shims run only the selected ones ("pyenv: python3.12: command not
# found"): for PYTHON=python3.X that does not run, take the newest pyenv-installed 3.X instead.
PY := $(shell if $(PYTHON) -c '' 2>/dev/null; then echo $(PYTHON);   else v=$$(echo '$(PYTHON)' | sed -n 's/^python\(3\.[0-9][0-9]*\)$$/\1/p');   r=$$(pyenv root 2>/dev/null); d=$$(ls -d "$$r"/versions/$$v.* 2>/dev/null | sort -V | tail -n 1);   if [ -n "$$v" ] && [ -x "$$d/bin/python$$v" ]; then echo "$$d/bin/python$$v"; else echo $(PYTHON); fi; fi)
PY_VERSION := $(shell $(PY) -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)
VENV := $(if $(filter 3.11,$(PY_VERSION)),.venv,.venv-$(PY_VERSION))
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: demo test fmus setup valgrind clean

$(STAMP): pyproject.toml requirements.lock
	@test -n "$(PY_VERSION)" || { echo "cannot run PYTHON=$(PYTHON): name an installed python3.11, 3.12 or 3.13" >&2; exit 1; }
	@$(PY) -c 'import sys; v = sys.version_info[:2]; sys.exit(0 if (3, 11) <= v <= (3, 13) else "kneecosim needs Python 3.11, 3.12 or 3.13, found %d.%d" % v)'
	@if [ -d $(VENV) ] && [ "$$($(BIN)/python -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)" != "$(PY_VERSION)" ]; then \
	  echo "$(VENV) does not run Python $(PY_VERSION): recreating it"; $(PY) -m venv --clear $(VENV); fi
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	@touch $@

setup: $(STAMP)

fmus: $(STAMP)
	$(BIN)/kneecosim build

demo: fmus
	$(BIN)/kneecosim run scenarios/leg_replay.yaml

test: fmus valgrind
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q
	$(BIN)/python -m pytest -q examples  # a user project of its own (examples/pytest.ini): the pytest plug-in as users run it

# The FMU memory tests run the binaries under valgrind; install it (Debian package) where it is missing.
valgrind:
	@command -v valgrind >/dev/null 2>&1 || { echo "installing valgrind for the FMU memory tests"; \
	  (apt-get update -qq && apt-get install -y -qq valgrind >/dev/null) || \
	  { echo "could not install valgrind: run 'apt-get install valgrind' as root"; exit 1; }; }

clean:
	rm -rf build fmus/dist
