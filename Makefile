# evorobo: the two commands a new user needs are `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# The exact versions `make install` installs (the ones the suite passed with), for Linux x86-64
# and Python 3.11-3.13. Regenerate with `make lock` after `make test-latest` passed.
LOCK := requirements.lock
# `make lock`'s resolver, pinned so that one pyproject gives one lock; installed from PyPI into
# $(LOCKVENV) only when regenerating.
UV_VERSION := 0.13.15
LOCKVENV := .venv-lock
LATEST := .venv-latest

.PHONY: install demo test test-latest lock bench lint clean browser docs

install: $(STAMP)

# pip and setuptools at the lock's versions first (setuptools builds the editable install, so no
# build isolation fetches a newer one), then evorobo with its test extra, every package pinned
# by the lock; lockcheck fails if anything it needs is missing from the lock or at another
# version (a pyproject changed without `make lock`).
$(STAMP): pyproject.toml $(LOCK)
	@$(PYTHON) -c "import sys; v = sys.version_info[:2]; (3, 11) <= v <= (3, 13) or print(f'make install: warning: $(LOCK) is tested on Python 3.11-3.13, this is {v[0]}.{v[1]}', file=sys.stderr)"
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -c $(LOCK) pip setuptools
	$(BIN)/python -m pip install --quiet --no-build-isolation -c $(LOCK) -e ".[test]"
	$(BIN)/python tools/lockcheck.py $(LOCK) --extras test
	touch $(STAMP)

demo: install
	$(BIN)/evorobo reproduce --quick

test: install browser
	$(BIN)/ruff check src tests tools examples
	$(BIN)/mypy  # the engine's public API, fully annotated (pyproject.toml [tool.mypy])
	$(BIN)/python -m pytest -q -p no:cacheprovider

# The check to run before `make lock`: a fresh venv with the newest versions pyproject allows,
# lint and the whole suite; then the differences from the lock. Its start time, kept when the
# suite passes, is the cut-off `make lock` resolves at, so the lock holds what was tested.
test-latest: browser
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	date -u +%Y-%m-%dT%H:%M:%SZ > $(LATEST)/.started
	$(LATEST)/bin/python -m pip install --quiet --upgrade pip setuptools
	$(LATEST)/bin/python -m pip install --quiet --upgrade -e ".[test]"
	$(LATEST)/bin/ruff check src tests tools examples
	$(LATEST)/bin/mypy
	$(LATEST)/bin/python -m pytest -q -p no:cacheprovider
	$(LATEST)/bin/python tools/lockcheck.py $(LOCK) --extras test --diff
	cp $(LATEST)/.started $(LATEST)/.passed

# Regenerate $(LOCK) from pyproject: its dependencies, every extra, pip and the build-system's
# requirements; one version per package where one version serves Python 3.11-3.13
# (--fork-strategy fewest); packages uploaded after the last passing `make test-latest` are
# left out.
lock:
	test -x $(LOCKVENV)/bin/uv && $(LOCKVENV)/bin/uv --version | grep -q "uv $(UV_VERSION)" \
	  || { $(PYTHON) -m venv $(LOCKVENV) && $(LOCKVENV)/bin/python -m pip install --quiet "uv==$(UV_VERSION)"; }
	@test -f $(LATEST)/.passed || echo "make lock: warning: no passing make test-latest: resolving the newest versions, untested" >&2
	$(PYTHON) -c "import tomllib; print('pip'); print(*tomllib.load(open('pyproject.toml', 'rb'))['build-system']['requires'], sep='\n')" \
	  | $(LOCKVENV)/bin/uv pip compile pyproject.toml - --all-extras --universal \
	    --fork-strategy fewest --python-version 3.11 --custom-compile-command "make lock" \
	    $$(test -f $(LATEST)/.passed && echo --exclude-newer $$(cat $(LATEST)/.passed)) \
	    --quiet -o $(LOCK)

bench: install
	$(BIN)/python tools/bench/bench_all.py --out results/bench.json
	$(BIN)/python -m pytest -q -m slow -p no:cacheprovider || [ $$? -eq 5 ]  # 5: no slow tests

# Headless Chromium for the report's browser test (installs Debian's packages when missing).
browser:
	@bash tools/ensure-chromium.sh

# The docs site (mkdocs.yml: the guides of docs/ and the API reference from the docstrings) into
# site/; open site/index.html. --strict: a broken link, anchor or docstring reference fails.
docs: install
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

lint: install
	$(BIN)/ruff check src tests tools examples
	$(BIN)/mypy

clean:
	rm -rf $(VENV) $(LATEST) $(LOCKVENV) build dist site results report .pytest_cache .ruff_cache .mypy_cache
